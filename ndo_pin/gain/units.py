"""Per-joint arguments of the gain tools: one value per velocity coordinate, in its own unit.

A revolute joint's entries are in rad/s, a prismatic joint's in m/s; mixing them in one
model is why the velocity box and the noise σ are per joint and not a single number.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from ndo_pin.errors import InvalidInputError

__all__ = ["joint_units", "per_joint", "velocity_box"]


def per_joint(model: pin.Model, name: str, value: float | ArrayLike) -> np.ndarray:
    """A positive finite scalar or (nv,) array as a new (nv,) array.

    Raises:
        InvalidInputError: wrong shape, not finite, or not positive (the message names it).
    """
    nv = model.nv
    try:
        array = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise InvalidInputError(
            f"expected {name} as a positive finite scalar or shape ({nv},), got {value!r:.80}"
        ) from None
    if array.ndim == 0:
        array = np.full(nv, float(array))
    if array.shape != (nv,) or not np.all(np.isfinite(array)) or np.any(array <= 0):
        raise InvalidInputError(
            f"expected {name} as a positive finite scalar or shape ({nv},), got {value!r:.80}"
        )
    return array


def velocity_box(model: pin.Model, dq_max: float | ArrayLike) -> np.ndarray:
    """The half-widths |q̇ⱼ| ≤ dq_maxⱼ [rad/s or m/s], (nv,)."""
    return per_joint(model, "dq_max", dq_max)


def joint_units(model: pin.Model) -> list[str]:
    """ "rad" or "m" per velocity coordinate: prismatic joints are in metres."""
    units = []
    for joint in model.joints[1:]:
        kind = joint.shortname()
        unit = "m" if "Prismatic" in kind or kind.startswith("JointModelP") else "rad"
        units += [unit] * joint.nv
    return units
