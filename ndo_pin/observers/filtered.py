"""The filtered-dynamics observer: the momentum balance through a first-order Tustin filter.

Continuous time, with p = M(q) q̇ and β = Cᵀq̇ − G (``balance``), the observer low-passes the
inverse dynamics written with the momentum's derivative instead of the acceleration,

    f̂ = ω/(s + ω) · [s(M q̇) − Cᵀq̇ + G − τ] = ω/(s + ω) · [s p − β − τ],

and since s p − β − τ = f_dis, f̂ = ω/(s + ω) f_dis: the momentum observer's transfer
function, with no inversion of M. The filter ω s/(s + ω) on p is realisable (proper), so no
acceleration is measured. ω is in rad/s (a peer implementation calls the same number Hz;
here ω = 2π f_c).

Discretization: Tustin, s → (2/dt)(z − 1)/(z + 1), on both filters, with the held torque's
exact integral (τ_k over the interval, not the trapezoid of two samples of it). Written out,

    f̂_k+1 = a f̂_k + (1 − a) f̄_k,      a = (2 − ω dt)/(2 + ω dt),

with f̄_k the interval's mean disturbance of the momentum balance. It is the momentum observer
with its exact pole exp(−ω dt) replaced by Tustin's (1, 1) Padé approximant of it: the two
agree to O((ω dt)³) per step. Stable for every dt > 0 (|a| < 1); beyond ω dt = 2 the pole a
turns negative and f̂ alternates in sign while it converges (no divergence bound exists).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from ndo_pin.friction import FrictionModel
from ndo_pin.observers.balance import MomentumBalanceObserver, per_joint

__all__ = ["FilteredDynamicsObserver"]


class FilteredDynamicsObserver(MomentumBalanceObserver):
    """f̂ = ω/(s + ω)·[s(M q̇) − Cᵀq̇ + G − τ] by Tustin (module docstring); one gain, ω.

    Args:
        model: nominal Pinocchio model (or a name or URDF path for ``load_model``); the
            observer keeps a reference and its own Data.
        bandwidth: ω [rad/s] (not Hz), one number or one per joint (nv,): each joint's
            estimate follows 1 − exp(−ω t) after a step, in every pose.
        friction: a known joint friction (``JointFriction`` or a callable ``dq -> τ_f``)
            taken off the torque; ``None``.

    Raises:
        GainError: a bandwidth that is not positive and finite, or of the wrong shape.
    """

    def __init__(
        self,
        model: pin.Model | str,
        bandwidth: float | ArrayLike = 45.0,
        friction: FrictionModel | None = None,
    ) -> None:
        super().__init__(model, friction)
        self._omega = per_joint("bandwidth", bandwidth, self._nv, "[rad/s]")
        self._dt_cached, self._pole = -1.0, np.ones(self._nv)

    @property
    def bandwidth(self) -> np.ndarray:
        """ω per joint [rad/s], (nv,), read-only."""
        return self._omega

    def pole(self, dt: float) -> np.ndarray:
        """Tustin's pole a = (2 − ω dt)/(2 + ω dt) per joint at the interval dt [s], (nv,)."""
        scaled = self._omega * dt
        return (2.0 - scaled) / (2.0 + scaled)

    def _filter(self, mean, dt, mass):
        if dt != self._dt_cached:  # dt is almost always constant: the pole once
            self._pole, self._dt_cached = self.pole(dt), dt
        return mean + self._pole * (self._f_hat - mean)

    def _load_kernel(self):
        from ndo_pin.observers.balance_step import fdo_update

        return fdo_update

    def _compiled(self, M, C, G, dq, tau, dt, p0, b0):
        if dt != self._dt_cached:
            self._pole, self._dt_cached = self.pole(dt), dt
        return self._kernel(M, C, G, dq, tau, dt, p0, b0, self._f_hat, self._pole)

    def _commit(self, pending) -> None:
        """Nothing beyond the estimate."""
