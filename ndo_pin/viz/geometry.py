"""Visual geometry for a robot: the model and the shapes a viewer draws for it.

``load_model`` returns only kinematics and dynamics. A viewer also needs the visual shapes,
and they must be attached to the same joints, so :func:`load_visual` takes the same ``source``
as :func:`ndo_pin.load_model` and returns both together:

* the bundled arm or a URDF file: ``<visual>`` elements through ``pin.buildGeomFromUrdf``;
* an example-robot-data name (``"ur5"``, ``"panda"``): that package's visual model (meshes);
* a bare ``pinocchio.Model``: the visuals of the robot of the same name if one is known and
  matches joint for joint, otherwise a stick figure (a sphere per joint, a rod per link);
* a model (or a URDF without ``<visual>``) placed as the Franka FR3: the FR3's meshes of
  franky-sim (``ndo_pin.viz.fr3``).
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import NamedTuple

import coal
import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from ndo_pin.errors import InvalidInputError, UrdfError
from ndo_pin.models.loading import (
    BUNDLED_MODELS,
    REDUCED_MODELS,
    bundled_urdf_path,
    load_model,
    robot_name,
)
from ndo_pin.models.validation import check_model

__all__ = [
    "VisualRobot",
    "check_configurations",
    "load_visual",
    "locked_visual",
    "main_color",
    "stick_figure",
]

# Stick-figure proportions [m]: thin enough not to hide the tip paths of a 1 m arm.
_JOINT_RADIUS = 0.05
_ROD_RADIUS = 0.025
_STICK_RGBA = np.array([0.55, 0.55, 0.6, 1.0])


class VisualRobot(NamedTuple):
    """A kinematic model with the visual shapes attached to its joints.

    Attributes:
        model: the robot, as ``ndo_pin.load_model`` returns it (nq, nv as in the source).
        visual_model: shapes for drawing; each object's ``parentJoint`` indexes ``model``.
        name: a label for the viewer's scene tree.
    """

    model: pin.Model
    visual_model: pin.GeometryModel
    name: str


def _looks_like_path(source: object) -> bool:
    text = str(source)
    return isinstance(source, os.PathLike) or text.endswith((".urdf", ".xml")) or os.sep in text


def _from_urdf(path: Path, model: pin.Model | None = None, package_dirs=()) -> VisualRobot:
    dirs = [str(path.parent), *map(str, package_dirs)]
    if model is None:
        model = load_model(path, package_dirs=dirs) if package_dirs else load_model(path)
    try:
        visual = pin.buildGeomFromUrdf(model, str(path), pin.GeometryType.VISUAL, package_dirs=dirs)
    except (ValueError, RuntimeError) as exc:
        raise UrdfError(f"{path}: Pinocchio could not build the visual geometry: {exc}") from None
    return VisualRobot(model, visual, model.name or path.stem)


def _from_example_robot_data(name: str) -> VisualRobot:
    import example_robot_data

    robot = example_robot_data.load(name)
    check_model(robot.model, name)
    return VisualRobot(robot.model, robot.visual_model, name)


def _same_joints(a: pin.Model, b: pin.Model) -> bool:
    return a.nq == b.nq and list(a.names) == list(b.names)


def _rod_between(start: np.ndarray, end: np.ndarray) -> tuple[coal.Cylinder, pin.SE3] | None:
    """A cylinder from ``start`` to ``end`` (coal cylinders run along their local z)."""
    offset = end - start
    length = float(np.linalg.norm(offset))
    if length < 1e-6:
        return None
    rotation = pin.Quaternion.FromTwoVectors(np.array([0.0, 0.0, 1.0]), offset / length)
    placement = pin.SE3(rotation.toRotationMatrix(), 0.5 * (start + end))
    return coal.Cylinder(_ROD_RADIUS, length), placement


def stick_figure(model: pin.Model) -> pin.GeometryModel:
    """Shapes for a model that carries no visual geometry of its own.

    A sphere at every joint, a rod from each joint to its children, and a rod and a sphere for
    every operational or fixed frame placed away from its joint (the bundled arm's "tip").

    Args:
        model: any Pinocchio model.

    Returns:
        A visual ``GeometryModel`` attached to ``model``'s joints.
    """
    geometry = pin.GeometryModel()

    def add(name: str, joint: int, shape: coal.CollisionGeometry, placement: pin.SE3) -> None:
        obj = pin.GeometryObject(name, joint, placement, shape)
        obj.meshColor = _STICK_RGBA
        geometry.addGeometryObject(obj)

    for joint in range(1, model.njoints):
        parent = model.parents[joint]
        add(f"joint_{joint}", joint, coal.Sphere(_JOINT_RADIUS), pin.SE3.Identity())
        rod = _rod_between(np.zeros(3), model.jointPlacements[joint].translation)
        if rod is not None:
            add(f"rod_{joint}", parent, rod[0], rod[1])
    end_types = (pin.FrameType.OP_FRAME, pin.FrameType.FIXED_JOINT)
    for index, frame in enumerate(model.frames):
        if frame.type not in end_types or frame.parentJoint == 0:
            continue
        rod = _rod_between(np.zeros(3), frame.placement.translation)
        if rod is None:
            continue
        add(f"frame_rod_{index}", frame.parentJoint, rod[0], rod[1])
        tip = pin.SE3(np.eye(3), frame.placement.translation)
        add(f"frame_{index}", frame.parentJoint, coal.Sphere(_JOINT_RADIUS), tip)
    return geometry


def _known_names() -> set[str]:
    from example_robot_data.robots_loader import ROBOTS

    return set(ROBOTS) | set(BUNDLED_MODELS)


def _fr3_meshes(model: pin.Model) -> VisualRobot | None:
    from ndo_pin.viz.fr3 import fr3_visual  # it builds on this module

    return fr3_visual(model)


def load_visual(
    source: str | os.PathLike | pin.Model | VisualRobot = "arm3r",
    package_dirs: Sequence[str | os.PathLike] = (),
) -> VisualRobot:
    """Load a robot together with its visual geometry.

    Args:
        source: anything :func:`ndo_pin.load_model` accepts (``"arm3r"``, a URDF path, an
            example-robot-data name, a ``pinocchio.Model``), or a :class:`VisualRobot`
            (returned unchanged).
        package_dirs: folders of a URDF's ``package://`` meshes, besides the URDF's own
            (``load_model``'s ``package_dirs``: every mesh must resolve then).

    Returns:
        The model and its visual shapes. For a ``pinocchio.Model`` the model returned is that
        same object; its visuals come from the robot of the same ``model.name`` when that robot
        has the same joints, otherwise from :func:`stick_figure`.

    Raises:
        UrdfError, ModelNotFoundError, UnknownRobotError, ModelError: as ``load_model``.
    """
    if isinstance(source, VisualRobot):
        return source
    if isinstance(source, pin.Model):
        model = load_model(source)
        name = model.name
        if name in _known_names():
            known = load_visual(name)
            if _same_joints(known.model, model):
                return VisualRobot(model, known.visual_model, name)
        return _fr3_meshes(model) or VisualRobot(model, stick_figure(model), name or "robot")
    if _looks_like_path(source):
        found = _from_urdf(Path(source), package_dirs=package_dirs or ())
        if len(found.visual_model.geometryObjects) == 0:  # franky's URDF has no <visual>
            model = found.model
            return _fr3_meshes(model) or VisualRobot(model, stick_figure(model), found.name)
        return found
    name = robot_name(str(source))  # "Panda" is "panda"; an unknown name raises here
    if name in BUNDLED_MODELS:
        return _from_urdf(bundled_urdf_path(name))
    if name in REDUCED_MODELS:  # e.g. "panda_arm": the robot's shapes, its joints locked
        robot, locked = REDUCED_MODELS[name]
        return locked_visual(_from_example_robot_data(robot), locked, name)
    return _from_example_robot_data(name)


def locked_visual(
    visual: VisualRobot, joints: Sequence[str], name: str | None = None
) -> VisualRobot:
    """``visual`` with ``joints`` fixed at their neutral position, in the model and the meshes.

    Args:
        visual: the robot to reduce (not modified).
        joints: names of the joints to lock.
        name: the reduced robot's name; ``None`` keeps ``visual.name``.

    Raises:
        InvalidInputError: a joint the model does not have.
    """
    model = visual.model
    missing = [joint for joint in joints if not model.existJointName(joint)]
    if missing:
        raise InvalidInputError(f"expected joints of {model.name!r} to lock, got {missing}")
    ids = sorted(model.getJointId(joint) for joint in joints)
    reduced, geometry = pin.buildReducedModel(model, visual.visual_model, ids, pin.neutral(model))
    return VisualRobot(reduced, geometry, visual.name if name is None else name)


def main_color(visual: VisualRobot) -> tuple[float, float, float]:
    """The most frequent (r, g, b) in [0, 1] of the robot's shapes (its legend swatch)."""
    colors = [tuple(obj.meshColor[:3]) for obj in visual.visual_model.geometryObjects]
    return max(set(colors), key=colors.count) if colors else (0.6, 0.6, 0.6)


def check_configurations(
    model: pin.Model, q: ArrayLike, rows: int | None, what: str = "q"
) -> np.ndarray:
    """Validate one configuration (nq,) (``rows`` None) or ``rows`` of them (rows, nq).

    Raises:
        InvalidInputError: another shape, NaN or inf (the message names ``what``).
    """
    array = np.asarray(q, dtype=float)
    want = (model.nq,) if rows is None else (rows, model.nq)
    if array.shape != want:
        raise InvalidInputError(f"expected {what} of shape {want}, got {array.shape}")
    if not np.all(np.isfinite(array)):
        raise InvalidInputError(f"expected finite {what}, got NaN or inf")
    return array
