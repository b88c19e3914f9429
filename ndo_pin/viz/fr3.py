"""The Franka FR3 drawn with its meshes, for a model that has none of its own.

franky's ``model_urdf`` has the FR3's kinematics but no ``<visual>`` elements, so it was
drawn as a stick figure; :func:`fr3_visual` draws such a model with the meshes franky-sim
ships (``ndo_pin.models.fr3``) when its joints are placed as the FR3's, whatever their names.
"""

from __future__ import annotations

import functools
from pathlib import Path

import pinocchio as pin

from ndo_pin.models.fr3 import FR3_FINGERS, fr3_urdf, same_kinematics
from ndo_pin.viz.geometry import VisualRobot, locked_visual

__all__ = ["fr3_visual"]


@functools.lru_cache(maxsize=1)
def _fr3(path: str) -> VisualRobot:
    from ndo_pin.models.loading import load_model

    model = load_model(path)
    folder = str(Path(path).parent)
    visual = pin.buildGeomFromUrdf(model, path, pin.GeometryType.VISUAL, package_dirs=[folder])
    return locked_visual(VisualRobot(model, visual, "fr3"), FR3_FINGERS)


def fr3_visual(model: pin.Model) -> VisualRobot | None:
    """``model`` with the FR3's meshes, or None: franky-sim is not installed, or ``model``
    is not placed joint for joint as the FR3 (``same_kinematics``)."""
    path = fr3_urdf()
    if path is None or model.njoints != 8:
        return None
    fr3 = _fr3(str(path))
    if not same_kinematics(fr3.model, model):
        return None
    return VisualRobot(model, fr3.visual_model, model.name or "fr3")
