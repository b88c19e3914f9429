"""A robot motion without the robot library: its arguments, report, errors and deadline.

``ndo_pin.live.franka`` runs the motions; the checks of their arguments (durations [s],
waypoints [rad]), what they report (``MotionReport``), how they fail
(``FrankaError``, and ``PlannerFailed`` inside the adapter) and when the waiting thread ends
one (``Deadline``: ``end`` [s] after its first cycle, on the robot's clock) are here, so
they can be read and tested without franky.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from ndo_pin.checks import finite_number
from ndo_pin.errors import InvalidInputError, NdoError

if TYPE_CHECKING:
    from ndo_pin.live.cycle import CycleState

__all__ = [
    "Deadline",
    "FrankaError",
    "MotionReport",
    "PlannerFailed",
    "joint_waypoints",
    "positive_seconds",
]


class FrankaError(NdoError, RuntimeError):
    """The robot refused a motion or the connection failed (franky's message inside)."""


class PlannerFailed(Exception):
    """franky's trajectory planner gave up on a motion (a ``RuntimeError`` from franky)."""


class MotionReport(NamedTuple):
    """How a motion went.

    Attributes:
        mode: ``"hold"``, ``"excite"`` or ``"track"``.
        cycles: callbacks run (samples given to the estimator).
        wall: wall-clock duration [s].
        stopped: ``"finished"``, ``"stopped"`` (by ``Franka.stop``), ``"complied"``
            (switched by ``Franka.comply``, then finished) or ``"interrupted"``.
    """

    mode: str
    cycles: int
    wall: float
    stopped: str


class Deadline:
    """The end of a motion's estimation: ``end`` [s] after its first cycle, or none.

    Args:
        end: [s] after the first cycle (robot clock); ``None``: the motion ends itself.
        ends_itself: the motion stops on its own at ``end`` (a hold: its waypoint's duration),
            so it is not stopped then unless it was switched to torque control (``comply``).
    """

    def __init__(self, end: float | None, ends_itself: bool) -> None:
        self.end, self.ends_itself = end, ends_itself
        self.first_t: float | None = None  # the first cycle's robot time [s]

    def note(self, cycle: CycleState) -> None:
        """Remember the robot time of the first cycle run."""
        if self.first_t is None and cycle.cycles:
            self.first_t = cycle.t

    def left(self, t: float) -> float | None:
        """Seconds left at robot time ``t`` [s]; ``None`` before the first cycle or no end."""
        return None if self.first_t is None or self.end is None else self.end - (t - self.first_t)

    def due(self, t: float, torque: bool) -> bool:
        """Whether the waiting thread stops the motion at robot time ``t`` [s]; ``torque``:
        the motion now runs in torque control."""
        # a hold ends on its own: stopping it at its deadline too swapped in a stop motion
        # for its last cycles, whose transient read as a contact
        return (
            self.end is not None
            and (torque or not self.ends_itself)
            and self.first_t is not None
            and t - self.first_t >= self.end
        )


def positive_seconds(name: str, value: object) -> float:
    """``value`` as a duration > 0 [s], named ``name`` in the message."""
    number = finite_number(name, value, "[s]")
    if number <= 0.0:
        raise InvalidInputError(f"expected {name} > 0 [s], got {value!r}")
    return number


def joint_waypoints(value: ArrayLike) -> np.ndarray:
    """``value`` as finite joint waypoints of a 7-joint arm [rad], (N, 7)."""
    points = np.asarray(value, dtype=float)
    if points.ndim != 2 or points.shape[1] != 7 or not np.all(np.isfinite(points)):
        raise InvalidInputError(f"expected waypoints of shape (N, 7), got {points.shape}")
    return points
