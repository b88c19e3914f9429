"""The acceleration-free nonlinear disturbance observer, eqs. (10)–(13), for any Pinocchio model.

Continuous time, with p(q̇) = Y q̇ and L = Y M⁻¹ (eq. 9):

    ψ̇ = −L ψ + L (C q̇ + G − τ − p(q̇)),    f̂ = ψ + p(q̇)                (10), (11)

which, because ABA(q, q̇, u) = M⁻¹(u − C q̇ − G), is ψ̇ = −Y·ABA(q, q̇, τ + f̂).
The error e = f_dis − f̂ obeys ė = −L e for a slowly varying f_dis (eq. 7).

Three discretizations over one sample interval [t_k, t_k+1] with τ_k held:

``"momentum"`` (default)
    From the discrete momentum balance, the disturbance averaged over the interval as the
    nominal model sees it, f̄ = M(q_k)(q̇_k+1 − q̇_k)/dt + C q̇_k + G − τ_k (one RNEA call,
    no measured acceleration), filtered implicitly:
    f̂_k+1 = f̂_k + dt·Y (M + dt·Y)⁻¹ (f̄ − f̂_k). Stable for every dt > 0 and accurate on stiff
    arms: where dt·L is large it returns f̄ itself. Use it unless you must match another code.
``"implicit"``
    Implicit Euler on ψ with C q̇ + G − τ − p frozen over the step. Stable for every dt, but
    in stiff directions its error grows like (dt·Y − M) q̈: only for slow, well-conditioned
    arms or to compare with published ψ-form code.
``"explicit"``
    Explicit Euler on ψ, the literal textbook form (one ABA call). Diverges once
    dt·|λ(L)| > 2: only for teaching and for reproducing that failure.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike
from scipy.linalg import lapack

from ndo_pin.errors import InvalidInputError
from ndo_pin.friction import FrictionModel
from ndo_pin.observers.base import SampledObserver
from ndo_pin.observers.gains import gain_matrix

__all__ = ["METHODS", "NonlinearDisturbanceObserver"]

METHODS = ("momentum", "implicit", "explicit")


class NonlinearDisturbanceObserver(SampledObserver):
    """Acceleration-free NDO with the paper's gain p(q̇) = c·X·q̇ or any p(q̇) = Y q̇.

    Args:
        model: nominal Pinocchio model (nq may differ from nv), or anything
            :func:`ndo_pin.load_model` accepts (a name or a URDF path); the observer keeps a
            reference and creates its own Data.
        gain: positive float c (Y = c·X, X the lower-triangular matrix of ones, eqs. 12–13),
            or an (nv, nv) matrix Y with Y + Yᵀ ≻ 0 [N·m·s/rad].
        method: ``"momentum"`` (default), ``"implicit"`` or ``"explicit"``; see the module
            docstring for when each is right.
        friction: a known joint friction (``JointFriction`` or a callable ``dq -> τ_f``)
            taken off the torque, so f̂ holds only what it does not explain; ``None``.

    Example:
        >>> obs = NonlinearDisturbanceObserver(load_model("arm3r"), gain=50.0)
        >>> f_hat = obs.update(q, dq, tau, dt)  # doctest: +SKIP
    """

    def __init__(
        self,
        model: pin.Model | str,
        gain: float | ArrayLike = 50.0,
        method: str = "momentum",
        friction: FrictionModel | None = None,
    ):
        if not isinstance(method, str) or method not in METHODS:
            raise InvalidInputError(f"expected method in {METHODS}, got {method!r}")
        super().__init__(model, friction)
        self._gain = gain_matrix(self._nv, gain)
        self._method = method
        self._step = getattr(self, f"_step_{method}")
        self._dt_cached = -1.0
        self._dt_gain = self._gain

    @property
    def gain(self) -> np.ndarray:
        """Y of p(q̇) = Y q̇ [N·m·s/rad], (nv, nv), read-only."""
        return self._gain

    @property
    def method(self) -> str:
        """The discretization in use."""
        return self._method

    def _scaled_gain(self, dt: float) -> np.ndarray:
        # dt is almost always constant: form dt·Y once, not every sample.
        if dt != self._dt_cached:
            self._dt_gain, self._dt_cached = dt * self._gain, dt
        return self._dt_gain

    def _filter(self, mass: np.ndarray, residual: np.ndarray, dt: float) -> np.ndarray:
        """dt·Y (M + dt·Y)⁻¹ r, the implicit-Euler correction, by one LU solve."""
        dt_gain = self._scaled_gain(dt)
        _, _, solution, info = lapack.dgesv(mass + dt_gain, residual)
        if info != 0:
            raise InvalidInputError(f"M + dt·Y is singular at this sample (LAPACK info {info})")
        return dt_gain.dot(solution)

    def _step_momentum(self, q0, dq0, q1, dq1, tau, dt):
        # The hot path: _filter is inlined, each small-array numpy call costs ~0.3 µs.
        model, data, f_hat = self._model, self._data, self._f_hat
        dt_gain = self._dt_gain if dt == self._dt_cached else self._scaled_gain(dt)
        # RNEA with the finite-difference acceleration is M(q_k) Δq̇/dt + C q̇_k + G: f̄ + τ.
        balance = pin.rnea(model, data, q0, dq0, (dq1 - dq0) * (1.0 / dt))
        system = pin.crba(model, data, q0) + dt_gain
        _, _, solution, info = lapack.dgesv(system, balance - tau - f_hat)
        if info != 0:
            raise InvalidInputError(f"M + dt·Y is singular at this sample (LAPACK info {info})")
        return f_hat + dt_gain.dot(solution)

    def _step_implicit(self, q0, dq0, q1, dq1, tau, dt):
        data = self._data
        momentum0 = self._gain.dot(dq0)
        psi = self._f_hat - momentum0
        target = pin.nonLinearEffects(self._model, data, q0, dq0) - tau - momentum0
        mass = pin.crba(self._model, data, q0)
        return psi + self._filter(mass, target - psi, dt) + self._gain.dot(dq1)

    def _step_explicit(self, q0, dq0, q1, dq1, tau, dt):
        acceleration = pin.aba(self._model, self._data, q0, dq0, tau + self._f_hat)
        return self._f_hat + self._gain.dot(dq1 - dq0) - self._scaled_gain(dt).dot(acceleration)
