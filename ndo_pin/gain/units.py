"""Per-joint arguments of the gain tools: one value per velocity coordinate, in its own unit.

A revolute joint's entries are in rad/s, a prismatic joint's in m/s; mixing them in one
model is why the velocity box and the noise σ are per joint and not a single number.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from ndo_pin.checks import positive_vector

__all__ = ["joint_units", "per_joint", "velocity_box"]


def per_joint(model: pin.Model, name: str, value: float | ArrayLike) -> np.ndarray:
    """A positive finite scalar or (nv,) array as a new (nv,) array.

    Raises:
        InvalidInputError: not real numbers, wrong shape, not finite, or not positive (the
            message names it).
    """
    return positive_vector(name, value, model.nv)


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
