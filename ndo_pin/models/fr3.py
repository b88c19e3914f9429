"""franky-sim's Franka FR3: its URDF with meshes, and whether a model has its kinematics.

franky's ``model_urdf`` (the URDF a Franka or franky-sim reports, the one ``live`` loads)
has the FR3's kinematics and inertias but no geometry: no ``<visual>``, no ``<collision>``.
franky-sim ships the FR3's URDF with its meshes (``assets/fr3.urdf`` and ``assets/meshes``;
its two finger joints are prismatic: :func:`load_fr3` locks them for a 7-joint arm).
:func:`same_kinematics` says whether a model's joints are placed as another's (joint for
joint, to 1 µm), whatever their names: then the FR3's meshes belong to it.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pinocchio as pin

__all__ = ["FR3_FINGERS", "fr3_urdf", "load_fr3", "same_kinematics"]

FR3_FINGERS = ("fr3_finger_joint1", "fr3_finger_joint2")
"""The prismatic finger joints of franky-sim's fr3.urdf."""
_SAME = 1e-6  # [m]: joint placements this close are the same kinematics


def fr3_urdf() -> Path | None:
    """franky-sim's ``assets/fr3.urdf`` (its meshes beside it), or None without franky-sim."""
    spec = importlib.util.find_spec("franky_sim")
    if spec is None or spec.origin is None:
        return None
    path = Path(spec.origin).parent / "assets" / "fr3.urdf"
    return path if path.is_file() else None


def load_fr3() -> pin.Model:
    """The FR3 of franky-sim's fr3.urdf, its fingers locked (nq = nv = 7).

    Raises:
        MissingDependencyError: franky-sim is not installed.
    """
    from ndo_pin.errors import MissingDependencyError
    from ndo_pin.models.loading import load_model

    path = fr3_urdf()
    if path is None:
        raise MissingDependencyError("the FR3 meshes come with franky-sim: pip install franky-sim")
    return load_model(path, lock_joints=list(FR3_FINGERS))


def same_kinematics(a: pin.Model, b: pin.Model) -> bool:
    """Whether ``a`` and ``b`` have the same joint tree, each joint placed the same (1 µm)."""
    if a.njoints != b.njoints or a.nq != b.nq or list(a.parents) != list(b.parents):
        return False
    return all(
        np.allclose(a.jointPlacements[j].homogeneous, b.jointPlacements[j].homogeneous,
                    atol=_SAME) for j in range(1, a.njoints)
    )  # fmt: skip
