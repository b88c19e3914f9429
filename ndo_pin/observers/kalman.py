"""The Kalman disturbance observer: the disturbance as a random walk beside the momentum.

Per joint, the state is x = (p, f) with p = M(q) q̇ the generalised momentum and f its
disturbance. Over one interval [t_k, t_k+1] with τ_k held, the momentum balance (``balance``)
is exactly p_k+1 = p_k + dt (τ_k + β̄_k + f̄_k), so the model is

    p_k+1 = p_k + dt (u_k + f_k),   f_k+1 = f_k + w_k,   y_k = p_k + v_k,

u = τ + β̄ known, w_k of σ = r·dt (r [N·m/s]: how fast the disturbance is expected to change)
and v_k the momentum's measurement noise, M(q_k) times the velocity noise σ_v [rad/s]:
var(v_k) = σ_v² Σ_i M_ji² for joint j (the cross-correlations that M brings are dropped, so
each joint is its own two-state filter). Q and R are thus set in units a user knows. The
filter is written on f̄_k, so p and p̂ never need to be differenced: with d = p̂ − p,

    ν = dt (f̄_k − f̂_k) − d_k,   f̂_k+1 = f̂_k + K_f ν,   d_k+1 = (K_p − 1) ν,

K = P⁻Hᵀ/(P⁻_pp + V) from the predicted covariance P⁻ = A P Aᵀ + diag(0, (r dt)²).

By default the covariance runs sample by sample (the exact filter, whose R follows the pose),
starting from its steady state at ``design_dt`` and ``q_ref``. With ``steady=True`` the gain
is that steady state's, fixed (``kalman_gain``: one root per joint, computed at construction),
and the per-sample work is that of the momentum observer. Either way the steady filter is,
for small r dt²/σ_p, the continuous one: f̂ = ω²/(s² + √2 ω s + ω²) f_dis per joint with
ω = √(r/σ_p), σ_p = σ_v √(Σ_i M_ji²): heavy joints (large σ_p) are filtered more. A Kalman
filter of this model is stable for every dt > 0: no discretization bound.

``covariance`` (per joint, of (p̂, f̂)) and ``uncertainty`` (σ of f̂ [N·m]) say how much the
filter trusts its estimate, e.g. to scale a contact threshold per joint.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from ndo_pin.checks import finite_vector
from ndo_pin.errors import GainError, InvalidInputError
from ndo_pin.friction import FrictionModel
from ndo_pin.observers.balance import MomentumBalanceObserver, per_joint
from ndo_pin.observers.gains import positive_gain
from ndo_pin.observers.kalman_gain import steady_covariance

__all__ = ["KalmanDisturbanceObserver"]


class KalmanDisturbanceObserver(MomentumBalanceObserver):
    """Per-joint Kalman filter of (p, f) measured through p = M q̇ (module docstring).

    Args:
        model: nominal Pinocchio model (or a name or URDF path for ``load_model``); the
            observer keeps a reference and its own Data.
        velocity_noise: σ_v [rad/s], the white noise on the measured q̇, one number or (nv,).
        rate: r [N·m/s], how fast the disturbance is expected to change, one number or
            (nv,): larger tracks faster and passes more noise (ω = √(r/σ_p) per joint).
        design_dt: the sampling interval [s] of the steady state (the initial covariance,
            and the fixed gain with ``steady``).
        steady: use the steady-state gain at ``design_dt`` and ``q_ref`` for every sample.
        q_ref: configuration [rad], (nq,), whose M sets the steady state's measurement
            noise; the model's neutral configuration if omitted.
        friction: a known joint friction (``JointFriction`` or a callable ``dq -> τ_f``)
            taken off the torque; ``None``.

    Raises:
        GainError: a noise, rate or design_dt that is not positive and finite, or so far
            apart that the steady state under- or overflows.
        InvalidInputError: a bad ``q_ref``.
    """

    def __init__(
        self,
        model: pin.Model | str,
        velocity_noise: float | ArrayLike = 1e-3,
        rate: float | ArrayLike = 10.0,
        design_dt: float = 1e-3,
        steady: bool = False,
        q_ref: ArrayLike | None = None,
        friction: FrictionModel | None = None,
    ) -> None:
        super().__init__(model, friction)
        nv = self._nv
        self._noise = per_joint("velocity_noise", velocity_noise, nv, "[rad/s]")
        self._rate = per_joint("rate", rate, nv, "[N·m/s]")
        self._design_dt = positive_gain("design_dt", design_dt, "[s]")
        if not isinstance(steady, bool | np.bool_):
            raise InvalidInputError(f"expected steady as True or False, got {steady!r:.80}")
        self._steady = bool(steady)
        model = self._model
        q_ref = pin.neutral(model) if q_ref is None else finite_vector("q_ref", q_ref, model.nq)
        variance = self._variance(pin.crba(model, self._data, q_ref))
        if not np.all(np.isfinite(variance)):
            raise InvalidInputError(
                f"expected q_ref with a finite mass matrix, got q_ref = {q_ref.tolist()}"
            )
        with np.errstate(all="ignore"):
            a, b, c = steady_covariance(self._design_dt, self._rate, variance)
        if not np.all(np.isfinite([a, b, c]) & (a > 0.0) & (c > 0.0)):
            raise GainError(
                "expected velocity_noise, rate and design_dt whose steady state is finite and"
                f" positive, got σ_v = {self._noise.tolist()} rad/s, r = {self._rate.tolist()}"
                f" N·m/s, dt = {self._design_dt!r} s (a variance under- or overflows)"
            )
        innovation = a + variance
        self._steady_gain = np.array([a / innovation, b / innovation])
        self._prior = np.array([a, b, c])
        self._initial = self._posterior(self._prior, variance)
        self._covariance, self._error = self._initial.copy(), np.zeros(nv)

    def _variance(self, mass: np.ndarray) -> np.ndarray:
        # var of each measured momentum: σ_v² Σ_i M_ji² (a joint's own σ_v, M symmetric)
        return (mass * mass).dot(self._noise * self._noise)

    @staticmethod
    def _posterior(prior: np.ndarray, variance: np.ndarray) -> np.ndarray:
        a, b, c = prior
        innovation = a + variance
        scale = variance / innovation
        return np.array([a * scale, b * scale, c - b * b / innovation])

    @property
    def velocity_noise(self) -> np.ndarray:
        """σ_v per joint [rad/s], (nv,), read-only."""
        return self._noise

    @property
    def rate(self) -> np.ndarray:
        """r per joint [N·m/s], (nv,), read-only."""
        return self._rate

    @property
    def design_dt(self) -> float:
        """The interval [s] of the steady state (initial covariance; the gain if steady)."""
        return self._design_dt

    @property
    def steady(self) -> bool:
        """Whether the gain is the fixed steady-state one."""
        return self._steady

    @property
    def steady_gain(self) -> np.ndarray:
        """The steady-state gain (K_p [-], K_f [1/s]) per joint at design_dt, (2, nv)."""
        return self._steady_gain.copy()

    @property
    def covariance(self) -> np.ndarray:
        """The posterior covariance of (p̂, f̂) per joint after the last sample, (nv, 2, 2)
        [(N·m·s)², N·m²·s; N·m²·s, (N·m)²]."""
        a, b, c = self._covariance
        return np.stack([np.stack([a, b], axis=-1), np.stack([b, c], axis=-1)], axis=-2)

    @property
    def uncertainty(self) -> np.ndarray:
        """σ of f̂ per joint [N·m], (nv,): √ of the posterior covariance's f entry."""
        return np.sqrt(self._covariance[2])

    @property
    def momentum_error(self) -> np.ndarray:
        """d = p̂ − p at the last sample [N·m·s], (nv,) (a copy)."""
        return self._error.copy()

    def _resume(self, q, dq, estimate, error: np.ndarray, covariance: np.ndarray) -> None:
        """Continue from a state another run left (``estimate``'s batch path): the sample,
        f̂, d (nv,) and the covariance rows a, b, c (3, nv)."""
        super().reset(q, dq, estimate)
        self._error, self._covariance = np.array(error), np.array(covariance)

    def reset(self, q=None, dq=None, estimate=None) -> None:
        """Forget the past: f̂ = ``estimate`` (zeros if omitted), p̂ = p, and the covariance
        back at its steady state (``design_dt``, ``q_ref``)."""
        super().reset(q, dq, estimate)
        self._covariance, self._error = self._initial.copy(), np.zeros(self._nv)

    def _filter(self, mean, dt, mass):
        innovation = dt * (mean - self._f_hat) - self._error
        if self._steady:
            gain_p, gain_f = self._steady_gain
            covariance = self._covariance
        else:
            variance = self._variance(mass)
            a0, b0, c0 = self._covariance
            process = (self._rate * dt) ** 2
            c, b = c0 + process, b0 + dt * c0
            a = a0 + dt * (b0 + b)
            total = a + variance
            gain_p, gain_f = a / total, b / total
            covariance = np.array([gain_p * variance, gain_f * variance, c - b * gain_f])
        self._pending = ((gain_p - 1.0) * innovation, covariance)
        return self._f_hat + gain_f * innovation

    def _load_kernel(self):
        from ndo_pin.observers.balance_step import kalman_update

        rows = (self._noise * self._noise, self._rate, *self._steady_gain)
        self._params = np.array(rows)
        return kalman_update

    def _compiled(self, M, C, G, dq, tau, dt, p0, b0):
        p1, b1, f_hat, error, covariance = self._kernel(
            M, C, G, dq, tau, dt, p0, b0, self._f_hat, self._error, self._covariance,
            self._params, self._steady,
        )  # fmt: skip
        self._pending = (error, covariance)
        return p1, b1, f_hat

    def _commit(self, pending) -> None:
        self._error, self._covariance = pending
