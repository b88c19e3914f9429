"""The classical disturbance observer (DOB): nominal inverse dynamics and a low-pass Q filter.

This is the linear design the paper contrasts with (its introduction, refs. [1–2]): invert a
nominal plant on the measured motion, subtract the commanded torque, and low-pass the
result with a filter Q(s) whose relative degree makes the inverse realisable:

    f̂ = Q(s) [ M_n q̈ + n_n(q, q̇) − τ ],      Q(s) = (ω / (s + ω))ⁿ

The acceleration is the velocity differentiated over one sample, which is where the
classical DOB amplifies measurement noise by 1/dt before Q removes it. Two nominal plants:

``"rigid_body"`` (default)
    The full nominal model, residual f̄_k = RNEA(q_k, q̇_k, Δq̇/dt) − τ_k (one RNEA call):
    it estimates the same f_dis as the NDO, so the comparison is like for like. With
    ``order=1`` this is the NDO's "momentum" step with a constant L = ω·I in place of
    L(q) = Y M(q)⁻¹: the difference between the two observers is only where L comes from.
``"decoupled"``
    The textbook linear DOB: one constant inertia per joint, M_n = diag(M(q_ref)), n_n = 0.
    Its output is the lumped disturbance of each decoupled joint, which also contains
    gravity, Coriolis and inertial coupling: fine for rejecting disturbances in a joint
    loop, but not an estimate of f_dis (the paper's point against linear DOBs).

Q is a cascade of n first-order sections, each discretized with its exact pole
exp(−ω dt) and its input held over the interval: stable for every dt > 0 and exact for a
constant residual.
"""

from __future__ import annotations

import math
import numbers

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from ndo_pin.checks import finite_vector, real_array
from ndo_pin.errors import InvalidInputError
from ndo_pin.friction import FrictionModel
from ndo_pin.observers.base import SampledObserver
from ndo_pin.observers.gains import positive_gain

__all__ = ["NOMINALS", "LinearDisturbanceObserver"]

NOMINALS = ("rigid_body", "decoupled")


class LinearDisturbanceObserver(SampledObserver):
    """Classical DOB with Q(s) = (ω/(s + ω))ⁿ on a differentiated-velocity residual.

    Args:
        model: nominal Pinocchio model; the observer keeps a reference and its own Data.
        bandwidth: ω, the Q-filter cut-off [rad/s], in (0, MAX_GAIN].
        order: n, the relative degree of Q: 1 or 2 (2 is the classical choice: no direct
            feedthrough of the differentiated velocity).
        nominal: ``"rigid_body"`` or ``"decoupled"`` (module docstring).
        q_ref: configuration [rad], (nq,), whose diagonal inertia the decoupled plant uses;
            the model's neutral configuration if omitted. Ignored for ``"rigid_body"``.
        friction: a known joint friction (``JointFriction`` or a callable ``dq -> τ_f``)
            taken off the torque; ``None``.

    Raises:
        GainError: a bandwidth that is not positive and finite.
        InvalidInputError: an unknown ``order`` or ``nominal``, or a bad ``q_ref``.
    """

    def __init__(
        self,
        model: pin.Model | str,
        bandwidth: float = 45.0,
        order: int = 2,
        nominal: str = "rigid_body",
        q_ref: ArrayLike | None = None,
        friction: FrictionModel | None = None,
    ) -> None:
        omega = positive_gain("bandwidth", bandwidth, "[rad/s]")
        integral = isinstance(order, numbers.Integral) and not isinstance(order, bool)
        if not integral or order not in (1, 2):
            raise InvalidInputError(f"expected a Q-filter order of 1 or 2, got {order!r:.80}")
        if not isinstance(nominal, str) or nominal not in NOMINALS:
            raise InvalidInputError(f"expected nominal in {NOMINALS}, got {nominal!r:.80}")
        super().__init__(model, friction)
        model = self._model
        self._omega, self._order, self._nominal = omega, int(order), nominal
        if nominal == "decoupled":
            q_ref = pin.neutral(model) if q_ref is None else finite_vector("q_ref", q_ref, model.nq)
            self._inertia = np.diag(pin.crba(model, self._data, q_ref)).copy()
            if not np.all(np.isfinite(self._inertia)):
                raise InvalidInputError(
                    f"expected q_ref with a finite mass matrix, got q_ref = {q_ref.tolist()}"
                )
        self._stages = np.zeros((self._order, model.nv))
        self._pending: np.ndarray | None = None
        self._dt_cached, self._blend = -1.0, 0.0

    @property
    def bandwidth(self) -> float:
        """ω [rad/s]."""
        return self._omega

    @property
    def order(self) -> int:
        """Relative degree n of Q."""
        return self._order

    @property
    def nominal(self) -> str:
        """The nominal plant in use."""
        return self._nominal

    @property
    def stages(self) -> np.ndarray:
        """The Q filter's state: the output of each first-order section [N·m], (order, nv)."""
        return self._stages.copy()

    @property
    def nominal_inertia(self) -> np.ndarray | None:
        """The decoupled plant's inertia per joint [kg·m²], (nv,); ``None`` for rigid_body."""
        return None if self._nominal == "rigid_body" else self._inertia.copy()

    def reset(
        self,
        q: ArrayLike | None = None,
        dq: ArrayLike | None = None,
        estimate: ArrayLike | None = None,
        stages: ArrayLike | None = None,
    ) -> None:
        """Forget the past; every Q stage starts at ``estimate`` (zeros if omitted).

        Args:
            q: as :meth:`SampledObserver.reset`.
            dq: as :meth:`SampledObserver.reset`.
            estimate: as :meth:`SampledObserver.reset`.
            stages: the Q filter's state (order, nv) [N·m] to resume from (a run carried
                over from another observer); its last row is then the estimate.
        """
        if stages is not None:
            stages = real_array("stages", stages, copy=True)
            if stages.shape != (self._order, self._nv) or not np.all(np.isfinite(stages)):
                raise InvalidInputError(
                    f"expected finite stages of shape ({self._order}, {self._nv}), got shape"
                    f" {stages.shape}"
                )
            estimate = stages[-1]
        super().reset(q, dq, estimate)
        self._stages = np.tile(self._f_hat, (self._order, 1)) if stages is None else stages

    def _accept(self) -> None:
        # The Q stages advance only once the base class has accepted the step's estimate.
        self._stages, self._pending = self._pending, None

    def _step(self, q0, dq0, q1, dq1, tau, dt):
        if dt != self._dt_cached:
            self._blend, self._dt_cached = -math.expm1(-self._omega * dt), dt
        acceleration = (dq1 - dq0) * (1.0 / dt)
        if self._nominal == "rigid_body":
            residual = pin.rnea(self._model, self._data, q0, dq0, acceleration) - tau
        else:
            residual = self._inertia * acceleration - tau
        stages = self._stages.copy()
        for stage in stages:
            stage += self._blend * (residual - stage)
            residual = stage
        self._pending = stages
        return stages[-1].copy()
