"""Logs made from logs: repeats dropped, velocity from positions, torque from current.

Mixed into ``JointLog``; each method returns a new log (the log itself is frozen).
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from ndo_pin.errors import LogError
from ndo_pin.logs.fields import checked_matrix  # the log's own shape check

if TYPE_CHECKING:
    from ndo_pin.logs.drive_gains import DriveGains
    from ndo_pin.logs.joint_log import JointLog

__all__ = ["LogTransforms"]


class LogTransforms:
    """``cleaned``, ``with_velocity_from_positions``, ``with_torque_from_current``,
    ``with_drive_gains``."""

    def cleaned(self) -> JointLog:
        """The log with repeated samples dropped (and counted, with a warning), as a reader
        would drop them; the report adds to the one the log already has."""
        log = type(self).from_arrays(
            self.t,
            self.q,
            self.tau,
            self.dq,
            self.joint_names,
            f_ext=self.f_ext,
            f_dis=self.f_dis,
            labels=self.labels,
            start_ns=self.start_ns,
            source=self.source,
            current=self.current,
        )
        return replace(log, cleaning=log.cleaning.after(self.cleaning))

    def with_velocity_from_positions(self, window: int = 11, order: int = 2) -> JointLog:
        """The log with q̇ from its positions by a centred Savitzky–Golay differentiator.

        Zero delay (centred window; one-sided only at the first and last window//2
        samples); noise gain g = σ_q̇/σ_q = 1/(h·√(Σ i²)) for order ≤ 2 on a grid of step h,
        95.3 1/s for the defaults at 1 kHz; see ``ndo_pin.logs.velocity``. Uses each
        sample's own stamp (no resampling).

        Args:
            window: odd number of samples per fit, ≥ 3.
            order: polynomial degree, 1 ≤ order < window.
        """
        from ndo_pin.logs.velocity import velocity_from_positions

        return replace(self, dq=velocity_from_positions(self.t, self.q, window, order))

    def with_torque_from_current(self, current: ArrayLike, gains: ArrayLike) -> JointLog:
        """The log with τ = K·i per joint, for arms that log motor currents.

        Args:
            current: motor currents [A], (N, n), in the log's joint order.
            gains: torque constants times gear ratios K [N·m/A], a float or (n,).

        Raises:
            LogError: shapes that do not match the log, or non-finite values.
        """
        current = checked_matrix("current", current, len(self), self.n)
        try:
            gains = np.broadcast_to(np.array(gains, dtype=float), (self.n,))
        except (TypeError, ValueError):
            raise LogError(f"expected gains as a float or ({self.n},) [N·m/A]") from None
        if not (np.all(np.isfinite(current)) and all(math.isfinite(g) for g in gains)):
            raise LogError("expected finite currents and gains")
        return replace(self, tau=current * gains)

    def with_drive_gains(self, gains: DriveGains) -> JointLog:
        """The log with τ = k ∘ (i − i₀) from its motor currents, per joint by name.

        The currents stay in the log (``current``); torques it had are replaced.

        Args:
            gains: a ``DriveGains`` with a gain for every joint of the log (any order).

        Raises:
            LogError: a log without currents, or gains that lack one of its joints.
            InvalidInputError: not a ``DriveGains``.
        """
        from ndo_pin.errors import InvalidInputError
        from ndo_pin.logs.drive_gains import DriveGains

        if not isinstance(gains, DriveGains):
            raise InvalidInputError(
                "expected gains as a DriveGains (DriveGains.load(path)), got"
                f" {type(gains).__name__}"
            )
        if self.current is None:
            raise LogError(
                f"{self.source}: expected motor currents [A] to apply drive gains to, the log has"
                " none (columns current_<joint>)"
            )
        ordered = gains.for_joints(self.joint_names, self.source)
        return replace(self, tau=ordered.torque(self.current))
