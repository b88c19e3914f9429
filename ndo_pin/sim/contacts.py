"""External contact forces on the plant: a constant wrench at a frame over a time window.

A contact pushes on the TRUE robot only (the nominal model knows nothing of it), so it is
part of the disturbance f_dis the observers estimate. Its joint torque is J_f(q)ᵀ w, with
J_f the frame Jacobian in Pinocchio's LOCAL_WORLD_ALIGNED convention: w = (f, n) is given in
world-aligned axes [N, N·m] and acts at the frame's origin.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ndo_pin.errors import InvalidInputError

__all__ = ["TIME_TOLERANCE", "ContactForce"]

TIME_TOLERANCE = 1e-9
"""[s]: sample instants are k·dt only up to rounding; a window edge within this counts as hit."""


@dataclass(frozen=True)
class ContactForce:
    """A constant wrench at a frame, applied over [start, end).

    Attributes:
        frame: name of the model frame the wrench acts at (its origin).
        wrench: (f_x, f_y, f_z, n_x, n_y, n_z), world-aligned axes [N, N·m], (6,).
        start: switch-on time [s].
        end: switch-off time [s], > start; ``math.inf`` for "until the end of the run".
    """

    frame: str
    wrench: tuple[float, float, float, float, float, float]
    start: float = 0.0
    end: float = math.inf

    def __post_init__(self) -> None:
        wrench = tuple(float(w) for w in self.wrench)
        if len(wrench) != 6 or not all(math.isfinite(w) for w in wrench):
            raise InvalidInputError(
                f"expected a contact wrench of 6 finite numbers [N, N·m], got {self.wrench!r}"
            )
        if not (math.isfinite(self.start) and self.end > self.start):
            raise InvalidInputError(
                f"expected a finite start < end [s] for the contact at {self.frame!r}, got"
                f" start {self.start!r}, end {self.end!r}"
            )
        object.__setattr__(self, "wrench", wrench)

    def active(self, t: float) -> bool:
        """Whether the wrench acts at time t [s] (edges within ``TIME_TOLERANCE``)."""
        return self.start <= t + TIME_TOLERANCE < self.end
