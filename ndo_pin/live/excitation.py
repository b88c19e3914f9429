"""Excitation for identification on a real arm: seeded joint waypoints, scaled for safety.

An arm driven by a trajectory generator (franky's Ruckig-based ``JointWaypointMotion``)
needs targets, not a torque law: :func:`excitation_waypoints` draws them uniformly within
``fraction`` of each joint's range about its middle, keeps those whose whole path from the
previous one and from it back to the start (straight in joint space, checked at ``checks``
points) stays ``clearance``
above the floor (z = 0 in the base frame) with the wrist's joint origins (the last three)
at least ``reach`` from the base's vertical axis, and ends back at the start pose. Speed is the
robot's business: franky scales its limits by ``relative_dynamics_factor``.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from ndo_pin.checks import finite_vector
from ndo_pin.errors import InvalidInputError

__all__ = ["excitation_waypoints"]


def _safe(model: pin.Model, data: pin.Data, q: np.ndarray, clearance: float, reach: float) -> bool:
    pin.forwardKinematics(model, data, q)
    for joint in range(max(1, model.njoints - 3), model.njoints):  # the wrist's
        x, y, z = data.oMi[joint].translation
        if z < clearance or np.hypot(x, y) < reach:
            return False
    return True


def excitation_waypoints(
    model: pin.Model,
    start: ArrayLike,
    count: int = 14,
    *,
    fraction: float = 0.5,
    clearance: float = 0.2,
    reach: float = 0.15,
    lower: ArrayLike | None = None,
    upper: ArrayLike | None = None,
    checks: int = 8,
    seed: int = 0,
) -> np.ndarray:
    """``count`` seeded waypoints and the start pose again, (count + 1, nv) [rad].

    Args:
        model: the robot (nq == nv, revolute joints).
        start: the pose the arm is at [rad], (nv,); it must itself be safe.
        count: waypoints before the return to ``start``.
        fraction: of each joint's half range about its middle, in (0, 1].
        clearance: least height of the wrist's joint origins [m] (the hand hangs below).
        reach: least distance of those origins from the base's vertical axis [m].
        lower, upper: position limits [rad], (nv,), if tighter than the model's (a
            simulator's or a real arm's own).
        checks: points checked per segment, ≥ 1.
        seed: seed of the draws.

    Raises:
        InvalidInputError: a bad argument, an unsafe start, or no safe waypoint in 1000 draws.
    """
    nv = model.nv
    start = finite_vector("start", start, nv)
    if not 0.0 < fraction <= 1.0:
        raise InvalidInputError(f"expected fraction in (0, 1], got {fraction!r}")
    low = np.array(model.lowerPositionLimit, float)
    high = np.array(model.upperPositionLimit, float)
    if lower is not None:
        low = np.maximum(low, finite_vector("lower", lower, nv))
    if upper is not None:
        high = np.minimum(high, finite_vector("upper", upper, nv))
    if np.any(high <= low) or np.any(np.abs(low) > 1e10) or np.any(np.abs(high) > 1e10):
        raise InvalidInputError("expected finite position limits with lower < upper per joint")
    middle, half = 0.5 * (low + high), 0.5 * (high - low) * fraction
    data = model.createData()
    if not _safe(model, data, start, clearance, reach):
        raise InvalidInputError(
            f"expected a start pose whose joints are {clearance} m above the floor and {reach} m"
            f" from the base axis, got {start.tolist()}"
        )
    rng = np.random.default_rng(seed)
    steps = np.linspace(0.0, 1.0, max(int(checks), 1) + 1)[1:]

    def clear(a: np.ndarray, b: np.ndarray) -> bool:
        return all(_safe(model, data, a + s * (b - a), clearance, reach) for s in steps)

    path, previous = [], start
    for i in range(int(count)):
        for _ in range(1000):
            target = rng.uniform(middle - half, middle + half)
            # ...and from there home again, so the last segment is safe too
            if clear(previous, target) and clear(target, start):
                break
        else:
            raise InvalidInputError(f"no safe waypoint {i} in 1000 draws (seed {seed})")
        path.append(target)
        previous = target
    path.append(start)
    return np.array(path)
