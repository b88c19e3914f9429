"""The generalised-momentum observer (De Luca & Mattone), the baseline industry uses.

Continuous time, with p = M(q) q̇ the generalised momentum and β(q, q̇) = Cᵀ(q, q̇) q̇ − G(q):

    r(t) = K (p(t) − p(0) − ∫₀ᵗ (τ + β + r) ds)

Because ṗ = M q̈ + Ṁ q̇ and Ṁ = C + Cᵀ, ṗ − τ − β = M q̈ + C q̇ + G − τ = f_dis (eq. 3 of the
paper), so ṙ = K (f_dis − r): the error obeys ė = −K e, a first-order lag of bandwidth K that
does not depend on the configuration (the NDO's is ė = −Y M(q)⁻¹ e). It is the NDO with
p(q, q̇) = K M(q) q̇, provided the ψ-form keeps the term ∂p/∂q q̇ = K Ṁ q̇ (tests show both).

Discretization, from the discrete momentum balance over one sample interval [t_k, t_k+1] with
τ_k held (zero-order hold): p_k+1 − p_k = ∫ (τ + β + f_dis) dt exactly, so

    f̄_k = (p_k+1 − p_k)/dt − τ_k − (β_k + β_k+1)/2

is the disturbance averaged over the interval, up to the trapezoidal error in ∫β (second
order in dt); no acceleration, no M⁻¹. The lag is then solved exactly for a disturbance
constant over the interval, r_k+1 = f̄_k + exp(−K dt)(r_k − f̄_k): stable for every dt > 0
(‖exp(−K dt)‖ < 1 when K + Kᵀ ≻ 0) and free of the mass matrix's stiffness, so it is as
accurate on a light-wristed 7-DOF arm as on the 3R arm. Per update: one CRBA, one Coriolis
matrix and one gravity call, at the new sample only (the previous sample's terms are reused).

Reference: A. De Luca, R. Mattone, "Sensorless robot collision detection and hybrid
force/motion control", ICRA 2005.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike
from scipy.linalg import expm

from ndo_pin.errors import GainError
from ndo_pin.friction import FrictionModel
from ndo_pin.observers.base import SampledObserver
from ndo_pin.observers.gains import (
    min_symmetric_eigenvalue,
    positive_gain,
    real_gain_array,
)

__all__ = ["MomentumObserver", "momentum_gain", "momentum_terms"]


def momentum_gain(nv: int, gain: float | ArrayLike) -> np.ndarray:
    """The observer bandwidth matrix K [1/s], (nv, nv), read-only.

    Args:
        nv: the model's number of velocity coordinates.
        gain: a positive float k (K = k·I), (nv,) positive entries (K diagonal), or an
            (nv, nv) matrix with K + Kᵀ positive definite; entries at most ``MAX_GAIN``.

    Raises:
        GainError: not finite, not positive (definite), or of the wrong shape.
    """
    if np.ndim(gain) == 0 and not isinstance(gain, list | tuple):
        matrix = positive_gain("gain", gain, "[1/s]") * np.eye(nv)
    else:
        array = real_gain_array("gain", gain)
        if array.shape not in ((nv,), (nv, nv)):
            raise GainError(
                f"expected a gain of shape ({nv},) or ({nv}, {nv}), got shape {array.shape}"
            )
        matrix = np.diag(array) if array.ndim == 1 else array
        smallest = min_symmetric_eigenvalue(matrix)
        if smallest <= 0.0:
            raise GainError(
                "expected a positive definite gain K (K + Kᵀ ≻ 0), got smallest eigenvalue of"
                f" (K + Kᵀ)/2 = {smallest:.3g}"
            )
    matrix.setflags(write=False)
    return matrix


def momentum_terms(
    model: pin.Model, data: pin.Data, q: np.ndarray, dq: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The momentum observer's terms at one sample (its ``update``; the batch path forms the
    same two by batched RNEA, ``ndo_pin.estimation.batch``).

    Args:
        model: the nominal model; ``data`` is its scratch Data (overwritten).
        q: configuration [rad], (nq,); dq: velocity [rad/s], (nv,).

    Returns:
        p = M(q) q̇ [N·m·s] and β = Cᵀ(q, q̇) q̇ − G(q) [N·m], both (nv,), so that
        ṗ = τ + f_dis + β along any motion.
    """
    momentum = pin.crba(model, data, q).dot(dq)
    beta = pin.computeCoriolisMatrix(model, data, q, dq).T.dot(dq)
    beta -= pin.computeGeneralizedGravity(model, data, q)
    return momentum, beta


class MomentumObserver(SampledObserver):
    """Generalised-momentum residual r ≈ f_dis, same ``update`` convention as the NDO.

    Args:
        model: nominal Pinocchio model; the observer keeps a reference and its own Data.
        gain: K [1/s]: a positive float, (nv,) positive entries, or an (nv, nv) matrix with
            K + Kᵀ ≻ 0. Each joint's estimate settles like 1 − exp(−k t) in every pose.
        friction: a known joint friction (``JointFriction`` or a callable ``dq -> τ_f``)
            taken off the torque, so r holds only what it does not explain; ``None``.

    Example:
        >>> obs = MomentumObserver(load_model("arm3r"), gain=45.0)  # doctest: +SKIP
        >>> r = obs.update(q, dq, tau, dt)  # doctest: +SKIP
    """

    def __init__(
        self,
        model: pin.Model | str,
        gain: float | ArrayLike = 45.0,
        friction: FrictionModel | None = None,
    ) -> None:
        super().__init__(model, friction)
        self._gain = momentum_gain(self._nv, gain)
        diagonal = bool(np.all(self._gain == np.diag(np.diag(self._gain))))
        self._dt_cached = -1.0
        self._decay = np.eye(self._nv)
        # a diagonal K (None otherwise) decays each joint alone: exp(−k dt) as a vector,
        # recomputed when dt changes (a robot's float stamps change it in the last bits)
        self._k = np.diag(self._gain).copy() if diagonal else None
        self._decay_v = np.ones(self._nv)
        # Terms (p, β) of the last sample seen by _step, keyed by the identity of its arrays:
        # the base class stores exactly those arrays once it accepts the sample, so a match
        # means they belong to the committed previous sample. Not observable state.
        self._memo: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None = None
        self._kernel = None  # compile(): the compiled update and its two state buffers
        self._slot_memo: tuple[np.ndarray, np.ndarray, int] | None = None

    @property
    def gain(self) -> np.ndarray:
        """K [1/s], (nv, nv), read-only."""
        return self._gain

    def _decay_matrix(self, dt: float) -> np.ndarray:
        """exp(−K dt) of a K that is not diagonal (a diagonal one decays as a vector)."""
        if dt != self._dt_cached:
            self._decay = expm(-dt * self._gain)
            self._dt_cached = dt
        return self._decay

    def compile(self) -> bool:
        """Use the compiled update from now on (``ndo_pin.observers.momentum_step``), for a
        control loop: with a diagonal K the per-sample arithmetic after Pinocchio's three
        calls becomes one compiled call (the estimates agree to rounding). It imports numba
        and loads (or compiles, once per machine) the kernel now, so that the first update
        in a 1 kHz loop does not. After it, the array ``update_unchecked`` returns is
        overwritten two updates later (two buffers take turns); ``update`` still returns a
        copy.

        Returns:
            Whether the compiled update is used: ``False`` for a K that is not diagonal
            (its matrix exponential stays in NumPy).
        """
        if self._k is None:
            return False
        if self._kernel is None:
            from ndo_pin.observers.momentum_step import momentum_update

            nv = self._nv
            buffers = np.zeros((2, 4, nv))
            eye, zeros = np.eye(nv), np.zeros(nv)
            buffers[:, 3] = 1.0
            momentum_update(eye, eye, zeros, zeros, zeros, 1.0, buffers, 0)
            buffers[:, :3] = 0.0
            buffers[:, 3] = self._k
            rows = (buffers[0, 2], buffers[1, 2])
            self._kernel, self._buffers, self._rows = momentum_update, buffers, rows
        return True

    def _compiled_step(self, q0, dq0, q1, dq1, tau, dt):
        # Buffer `before` holds the committed sample's (p, β, r); `after` gets the new one.
        # A miss (after reset, or a rejected sample) rebuilds `before` from (q0, q̇0) in the
        # buffer r does not live in, so a rejected sample never overwrites the state.
        model, data, buffers, rows = self._model, self._data, self._buffers, self._rows
        memo = self._slot_memo
        if memo is not None and memo[0] is q0 and memo[1] is dq0 and self._f_hat is rows[memo[2]]:
            before = memo[2]
        else:
            before = 1 if self._f_hat is rows[1] else 0
            buffers[before, 0], buffers[before, 1] = momentum_terms(model, data, q0, dq0)
            buffers[before, 2] = self._f_hat
        after = 1 - before
        self._kernel(
            pin.crba(model, data, q1),
            pin.computeCoriolisMatrix(model, data, q1, dq1),
            pin.computeGeneralizedGravity(model, data, q1),
            dq1, tau, dt, buffers, before,
        )  # fmt: skip
        self._slot_memo = (q1, dq1, after)
        return rows[after]

    def _step(self, q0, dq0, q1, dq1, tau, dt):
        if self._kernel is not None:
            return self._compiled_step(q0, dq0, q1, dq1, tau, dt)
        memo = self._memo
        if memo is not None and memo[0] is q0 and memo[1] is dq0:
            momentum0, beta0 = memo[2], memo[3]
        else:
            momentum0, beta0 = momentum_terms(self._model, self._data, q0, dq0)
        momentum1, beta1 = momentum_terms(self._model, self._data, q1, dq1)
        self._memo = (q1, dq1, momentum1, beta1)
        mean = (momentum1 - momentum0) * (1.0 / dt) - tau - 0.5 * (beta0 + beta1)
        if self._k is not None:  # the same numbers as the diagonal matrix's product
            if dt != self._dt_cached:
                self._decay_v = np.exp(-dt * self._k)
                self._dt_cached = dt
            return mean + self._decay_v * (self._f_hat - mean)
        decay = self._decay if dt == self._dt_cached else self._decay_matrix(dt)
        return mean + decay.dot(self._f_hat - mean)
