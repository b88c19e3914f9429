"""The discrete momentum balance every momentum-based observer filters, and their base class.

With p = M(q) q̇ and β = Cᵀ(q, q̇) q̇ − G(q), ṗ = τ + β + f_dis along any motion (Ṁ = C + Cᵀ).
Over one interval [t_k, t_k+1] with τ_k held, integrating that identity gives

    f̄_k = (p_k+1 − p_k)/dt − τ_k − (β_k + β_k+1)/2,

the disturbance averaged over the interval, up to the trapezoidal error of ∫β (second order
in dt); no acceleration and no M⁻¹, so nothing in it is stiff on a light wrist. The momentum
observer (``momentum``) low-passes f̄ with an exact first-order pole. The sliding-mode,
Kalman and filtered-dynamics observers are other filters of the same f̄: they subclass
:class:`MomentumBalanceObserver` and implement only ``_filter``. One CRBA, one Coriolis matrix
and one gravity call per update, at the new sample only (the previous sample's terms are kept).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from ndo_pin.errors import GainError
from ndo_pin.friction import FrictionModel
from ndo_pin.observers.base import SampledObserver
from ndo_pin.observers.gains import MAX_GAIN, real_gain_array

__all__ = ["MomentumBalanceObserver", "balance_terms", "per_joint"]


def per_joint(name: str, value: float | ArrayLike, nv: int, unit: str, zero: bool = False):
    """A gain given as one number or one per joint, as a read-only (nv,) float array.

    Args:
        name: the gain's name, for the message.
        value: a real number or (nv,) of them, each > 0 (≥ 0 with ``zero``), ≤ ``MAX_GAIN``.
        nv: the number of joints.
        unit: the gain's unit, for the message.
        zero: whether 0 is allowed (a term switched off).

    Raises:
        GainError: not real, not finite, out of range, or of the wrong shape.
    """
    if isinstance(value, bool | np.bool_) or isinstance(value, str | bytes):
        raise GainError(f"expected {name} as a number {unit} or ({nv},) of them, got {value!r:.80}")
    array = real_gain_array(name, value)
    if array.ndim == 0:
        array = np.full(nv, float(array))
    if array.shape != (nv,):
        raise GainError(f"expected {name} as a number or shape ({nv},), got shape {array.shape}")
    low = array.min()
    if low < 0.0 or (low == 0.0 and not zero):
        bound = ">= 0" if zero else "> 0"
        index = int(np.argmin(array))
        raise GainError(
            f"expected {name} {bound} {unit} (at most {MAX_GAIN:g}), got {float(low)!r} at"
            f" joint {index}"
        )
    array.setflags(write=False)
    return array


def balance_terms(
    model: pin.Model, data: pin.Data, q: np.ndarray, dq: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """p = M(q) q̇ [N·m·s], β = Cᵀ(q, q̇) q̇ − G(q) [N·m], both (nv,), and M(q) [kg·m²],
    (nv, nv) (a copy: ``data`` is overwritten by the next call)."""
    mass = pin.crba(model, data, q).copy()
    beta = pin.computeCoriolisMatrix(model, data, q, dq).T.dot(dq)
    beta -= pin.computeGeneralizedGravity(model, data, q)
    return mass.dot(dq), beta, mass


class MomentumBalanceObserver(SampledObserver):
    """Base class: forms f̄_k (module docstring) and hands it to ``_filter``.

    Subclasses implement ``_filter(mean, dt, mass) -> estimate`` from f̄_k [N·m], (nv,), the
    interval [s] and M(q_k+1), using ``self._f_hat`` and their own state; like ``_step`` it
    must not change state: it leaves what to commit in ``self._pending``, which ``_commit``
    applies once the base class has accepted the estimate.
    """

    def __init__(self, model: pin.Model | str, friction: FrictionModel | None = None) -> None:
        super().__init__(model, friction)
        # Terms of the last sample _step saw, keyed by the identity of its arrays (the base
        # class stores exactly those once it accepts the sample): not observable state.
        self._memo: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None = None
        self._pending = None
        self._kernel = None  # compile(): the subclass's compiled update

    def compile(self) -> bool:
        """Use the compiled update from now on (``ndo_pin.observers.balance_step``), for a
        control loop: after Pinocchio's three calls, the rest of a sample is one compiled
        call (the estimates agree with NumPy's to rounding). It imports numba and loads (or
        compiles, once per machine) the kernel now, not at a control loop's first sample.

        Returns:
            ``True``: every observer of this family has one.
        """
        if self._kernel is None:
            nv = self._nv
            eye, zeros = np.eye(nv), np.zeros(nv)
            kernel = self._load_kernel()
            self._kernel = kernel
            self._compiled(eye, eye, zeros, zeros, zeros, 1.0, zeros, zeros)  # warm-up
            self._pending = None
        return True

    def _load_kernel(self):
        raise NotImplementedError

    def _compiled(self, M, C, G, dq, tau, dt, p0, b0):
        """The compiled step: returns (p, β, estimate) of the new sample and sets
        ``self._pending``."""
        raise NotImplementedError

    def _filter(self, mean: np.ndarray, dt: float, mass: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def _commit(self, pending) -> None:
        raise NotImplementedError

    def _accept(self) -> None:
        self._commit(self._pending)
        self._pending = None

    def _step(self, q0, dq0, q1, dq1, tau, dt):
        memo = self._memo
        if memo is not None and memo[0] is q0 and memo[1] is dq0:
            momentum0, beta0 = memo[2], memo[3]
        else:
            momentum0, beta0, _ = balance_terms(self._model, self._data, q0, dq0)
        if self._kernel is not None:
            model, data = self._model, self._data
            momentum1, beta1, f_hat = self._compiled(
                pin.crba(model, data, q1),
                pin.computeCoriolisMatrix(model, data, q1, dq1),
                pin.computeGeneralizedGravity(model, data, q1),
                dq1, tau, dt, momentum0, beta0,
            )  # fmt: skip
            self._memo = (q1, dq1, momentum1, beta1)
            return f_hat
        momentum1, beta1, mass1 = balance_terms(self._model, self._data, q1, dq1)
        self._memo = (q1, dq1, momentum1, beta1)
        mean = (momentum1 - momentum0) * (1.0 / dt) - tau - 0.5 * (beta0 + beta1)
        return self._filter(mean, dt, mass1)
