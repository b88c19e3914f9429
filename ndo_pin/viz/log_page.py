"""A joint log replayed in meshcat: the arm moving as logged, f̂ as a force at its tip, and
each localized contact's force at its point with the candidates around it
(``ndo_pin.viz.contact_marks``)."""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from ndo_pin.errors import InvalidInputError, NdoError
from ndo_pin.logs import JointLog, configuration
from ndo_pin.models.frames import tip_frame
from ndo_pin.models.loading import REDUCED_MODELS, robot_name
from ndo_pin.viz.contact_marks import CONTACT_FORCE, contact_arrows, draw_contacts
from ndo_pin.viz.forces import equivalent_tip_force
from ndo_pin.viz.geometry import VisualRobot, load_visual, locked_visual
from ndo_pin.viz.scene import Scene

__all__ = ["log_page", "tip_frame", "visual_with_locks"]


def visual_with_locks(
    robot, lock_joints: Sequence[str] = (), package_dirs: Sequence[str | os.PathLike] = ()
) -> VisualRobot:
    """The robot's model and meshes, with ``lock_joints`` fixed at their neutral position
    (``package_dirs``: folders of a URDF's ``package://`` meshes).

    A reduced name (``"panda_arm"``, ``ndo_pin.models.loading.REDUCED_MODELS``) and a
    ``pinocchio.Model`` with fewer joints than the robot of its name are drawn with that
    robot's meshes, the missing joints locked.
    """
    if isinstance(robot, str) and not os.path.exists(robot):
        robot = robot_name(robot)  # "Panda_Arm" is "panda_arm"
    if isinstance(robot, str) and robot in REDUCED_MODELS:
        base, locked = REDUCED_MODELS[robot]
        robot, lock_joints = base, (*locked, *lock_joints)
    elif isinstance(robot, pin.Model) and not lock_joints:
        try:
            full = load_visual(robot.name).model
        except (NdoError, ValueError):  # no robot of that name: the model's own shapes
            return load_visual(robot)
        names = [full.names[i] for i in range(1, full.njoints)]
        own = [robot.names[i] for i in range(1, robot.njoints)]
        if set(own) < set(names):
            robot, lock_joints = robot.name, [n for n in names if n not in own]
    visual = load_visual(robot, package_dirs or ())
    return locked_visual(visual, lock_joints) if lock_joints else visual


def log_page(
    robot,
    log: JointLog,
    f_hat: np.ndarray,
    path: str | os.PathLike,
    *,
    lock_joints: Sequence[str] = (),
    frame: str | None = None,
    title: str = "ndo_pin: estimate on a joint log",
    fps: float = 30.0,
    package_dirs: Sequence[str | os.PathLike] | None = None,
    contacts: Sequence[Any] = (),
) -> Path:
    """Write an offline page replaying ``log`` with f̂ drawn as the equivalent tip force.

    Args:
        robot: anything :func:`ndo_pin.viz.load_visual` accepts (a name, a URDF path, a model).
        log: the log; its joints are matched to the robot's by name.
        f_hat: the estimate at the log's samples [N·m], (N, nv) (``Estimate.f_hat``).
        path: the HTML file to write.
        lock_joints: joints of ``robot`` the log does not move (fixed at neutral).
        frame: where the force is drawn; :func:`tip_frame` if omitted.
        fps: key frames per second [Hz]; only those samples are drawn.
        package_dirs: folders of a URDF's ``package://`` meshes (``load_visual``).
        contacts: ``Contact``s; the localized ones are drawn (force at the point, the
            consistent candidates as dots).

    Returns:
        The path written.
    """
    visual = visual_with_locks(robot, lock_joints, package_dirs or ())
    model = visual.model
    log = log.for_model(model, drop_extra=True)
    if np.shape(f_hat) != (len(log), model.nv):
        raise InvalidInputError(
            f"expected f_hat of shape ({len(log)}, {model.nv}), got {np.shape(f_hat)}"
        )
    frame = frame or tip_frame(model)
    wanted = np.arange(log.t[0], log.t[-1], 1.0 / fps)
    picked = np.unique(np.clip(np.searchsorted(log.t, wanted), 0, len(log) - 1))
    q = configuration(model, log.q[picked])
    data, frame_id = model.createData(), model.getFrameId(frame)
    tips = np.empty((len(picked), 3))
    for k, qk in enumerate(q):
        pin.framesForwardKinematics(model, data, qk)
        tips[k] = data.oMf[frame_id].translation
    arrows = {"f̂ as a tip force": (tips, equivalent_tip_force(model, q, f_hat[picked], frame))}
    if log.f_ext is not None:
        arrows["true f_ext"] = (tips, equivalent_tip_force(model, q, log.f_ext[picked], frame))
    at_point = contact_arrows(log.t[picked], contacts)
    if at_point is not None:
        arrows[CONTACT_FORCE] = at_point
    scene = Scene()
    scene.add_robot(visual, "arm", label=model.name or "robot")
    draw_contacts(scene, contacts)
    scene.add_path("tip", tips)
    scene.animate(log.t[picked], q, markers={"tip": tips}, arrows=arrows, fps=fps)
    return scene.save_html(path, title=title)
