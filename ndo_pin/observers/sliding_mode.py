"""The super-twisting sliding-mode observer on the generalised momentum.

Continuous time, with p = M(q) q̇, β = Cᵀ(q, q̇) q̇ − G(q) (``balance``), an estimate p̂ of the
momentum, its error e = p̂ − p and φ(e) = |e|^½ sign(e), per joint:

    p̂̇ = τ + β + σ − T₂ e − T₁ φ(e),      σ̇ = −S₁ sign(e) − S₂ e,      f̂ = σ.

Since ṗ = τ + β + f_dis, ė = (σ − f_dis) − T₂ e − T₁ φ(e): the super-twisting algorithm with
linear terms added (Moreno's generalised form). Its linear part alone gives
f̂ = S₂/(s² + T₂ s + S₂) f_dis, and with the defaults T₂ = 2ω, S₂ = ω² a critically damped
double pole at −ω: after a step F, f̂ = F (1 − (1 + ω t) e^{−ω t}). The switching terms
T₁ φ(e) and S₁ sign(e) add finite-time convergence and reject a disturbance whose rate
|ḟ_dis| stays below about S₁ (Levant's rule: S₁ = 1.1 L, T₁ = 1.5 √L for a bound L); they
act on the momentum error, so the mass matrix never enters and light wrists are no harder
than heavy shoulders. Nothing is smoothed: in discrete time sign(e) is applied as is
(sign(0) = 0), and the chattering it leaves is bounded by one step of each switching term,
S₁·dt in f̂ (0.011 N·m at the defaults at 1 kHz).

Discretization over one interval [t_k, t_k+1] with τ_k held: the known terms τ + β are
integrated exactly as the plant's momentum balance integrates them, so only f̄_k (the
interval's mean disturbance, ``balance``) enters; then symplectic Euler, e first:

    e_k+1 = e_k + dt (σ_k − f̄_k − T₂ e_k − T₁ φ(e_k)),
    σ_k+1 = σ_k − dt (S₁ sign(e_k+1) + S₂ e_k+1),

so f̂ at t_k+1 already answers the interval just ended. The linear part is stable iff
T₂ dt < 2 and S₂ dt² + 2 T₂ dt < 4, i.e. dt < (√(T₂² + 4 S₂) − T₂)/S₂ (``max_stable_dt``),
which is dt < 2(√2 − 1)/ω ≈ 0.83/ω at the defaults: ω < 828 rad/s at 1 kHz, the same bound
on every arm. Past it the error grows geometrically (the switching terms cannot hold it).
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from ndo_pin.checks import real_array
from ndo_pin.errors import InvalidInputError
from ndo_pin.friction import FrictionModel
from ndo_pin.observers.balance import MomentumBalanceObserver, per_joint

__all__ = ["SlidingModeObserver"]


class SlidingModeObserver(MomentumBalanceObserver):
    """Super-twisting observer on p = M q̇ (module docstring); two gains, ω and L.

    Args:
        model: nominal Pinocchio model (or a name or URDF path for ``load_model``); the
            observer keeps a reference and its own Data.
        bandwidth: ω [rad/s] of the linear part, one number or (nv,): T₂ = 2ω [1/s],
            S₂ = ω² [1/s²]; the estimate settles like 1 − (1 + ω t) e^{−ω t}.
        rate: L [N·m/s], the disturbance rate the switching terms are sized for, one number
            or (nv,), ≥ 0: S₁ = 1.1 L [N·m/s], T₁ = 1.5 √L [(N·m/s)^½]; 0 leaves the linear
            observer alone.
        friction: a known joint friction (``JointFriction`` or a callable ``dq -> τ_f``)
            taken off the torque; ``None``.

    Raises:
        GainError: a gain that is not finite, out of range or of the wrong shape.
    """

    def __init__(
        self,
        model: pin.Model | str,
        bandwidth: float | ArrayLike = 45.0,
        rate: float | ArrayLike = 10.0,
        friction: FrictionModel | None = None,
    ) -> None:
        super().__init__(model, friction)
        omega = per_joint("bandwidth", bandwidth, self._nv, "[rad/s]")
        rate = per_joint("rate", rate, self._nv, "[N·m/s]", zero=True)
        self._omega, self._rate = omega, rate
        gains = 1.5 * np.sqrt(rate), 2.0 * omega, 1.1 * rate, omega * omega
        for gain in gains:
            gain.setflags(write=False)
        self._t1, self._t2, self._s1, self._s2 = gains
        self._error = np.zeros(self._nv)

    @property
    def bandwidth(self) -> np.ndarray:
        """ω per joint [rad/s], (nv,), read-only."""
        return self._omega

    @property
    def rate(self) -> np.ndarray:
        """L per joint [N·m/s], (nv,), read-only."""
        return self._rate

    @property
    def gains(self) -> dict[str, np.ndarray]:
        """T₁ [(N·m/s)^½], T₂ [1/s], S₁ [N·m/s], S₂ [1/s²], each (nv,), read-only."""
        return {"T1": self._t1, "T2": self._t2, "S1": self._s1, "S2": self._s2}

    @property
    def momentum_error(self) -> np.ndarray:
        """e = p̂ − p at the last sample [N·m·s], (nv,) (a copy)."""
        return self._error.copy()

    def max_stable_dt(self) -> float:
        """The largest interval [s] at which the discrete linear part is stable (module
        docstring), over all joints: (√(T₂² + 4 S₂) − T₂)/S₂."""
        t2, s2 = self._t2, self._s2
        return float(np.min((np.sqrt(t2 * t2 + 4.0 * s2) - t2) / s2))

    def reset(
        self,
        q: ArrayLike | None = None,
        dq: ArrayLike | None = None,
        estimate: ArrayLike | None = None,
        momentum_error: ArrayLike | None = None,
    ) -> None:
        """Forget the past: σ = ``estimate`` (zeros if omitted) and e = ``momentum_error``.

        Args:
            q: as :meth:`SampledObserver.reset`.
            dq: as :meth:`SampledObserver.reset`.
            estimate: as :meth:`SampledObserver.reset`.
            momentum_error: e = p̂ − p [N·m·s], (nv,), to resume a run; zeros if omitted.
        """
        error = np.zeros(self._nv)
        if momentum_error is not None:
            error = real_array("momentum_error", momentum_error, copy=True)
            if error.shape != (self._nv,) or not np.all(np.isfinite(error)):
                raise InvalidInputError(
                    f"expected a finite momentum_error of shape ({self._nv},), got shape"
                    f" {error.shape} with values {error.ravel()[:8].tolist()}"
                )
        super().reset(q, dq, estimate)
        self._error = error

    def _filter(self, mean, dt, mass):
        error, sigma = self._error, self._f_hat
        root = np.sqrt(np.abs(error)) * np.sign(error)
        error = error + dt * (sigma - mean - self._t2 * error - self._t1 * root)
        sigma = sigma - dt * (self._s1 * np.sign(error) + self._s2 * error)
        if not math.isfinite(error.dot(self._ones_v)):
            sigma = sigma + math.nan  # a diverged e is refused with the estimate
        self._pending = error
        return sigma

    def _load_kernel(self):
        from ndo_pin.observers.balance_step import smo_update

        self._gain_rows = np.array([self._t1, self._t2, self._s1, self._s2])
        return smo_update

    def _compiled(self, M, C, G, dq, tau, dt, p0, b0):
        p1, b1, sigma, error = self._kernel(
            M, C, G, dq, tau, dt, p0, b0, self._f_hat, self._error, self._gain_rows
        )
        self._pending = error
        return p1, b1, sigma

    def _commit(self, pending) -> None:
        self._error = pending
