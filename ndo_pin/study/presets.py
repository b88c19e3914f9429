"""The studies ``python -m ndo_pin study`` runs: the paper's arm, the 7-DOF Panda, any robot.

Both keep the paper's controller (computed torque, K_p = 25 s⁻², K_d = 10 s⁻¹, 1 kHz) and
draw ±20 % link model error, Coulomb + viscous friction in every joint, a point payload at
the tool, white velocity noise up to 5 mrad/s and the base ripple ×0.5–1.5; three observers:
the paper's NDO (c = 50 on the arm, 100 on the Panda, as ``comparison.study``), the
momentum observer and a second-order DOB, both at KDL's 45 s⁻¹. Runs last 3 s, measured
after 1 s. Any other robot (a name or a URDF path) gets the Panda's study: its ranges, a
ripple on every joint, the payload at the frame ``tip`` or else the model's last frame.
"""

from __future__ import annotations

import dataclasses
import os
from pathlib import Path

from ndo_pin.models.loading import robot_name
from ndo_pin.models.source import as_model
from ndo_pin.sim.ripple import SinusoidalRipple
from ndo_pin.sim.scenarios import RIPPLE, Scenario
from ndo_pin.study.spec import ObserverChoice, Range, StudySpec

__all__ = ["PRESETS", "preset"]

PRESETS = ("arm3r", "panda")
"""The names ``preset`` takes: a study of the bundled arm and of the Panda."""


def _observers(ndo_gain: float) -> tuple[ObserverChoice, ...]:
    return (
        ObserverChoice(f"NDO c={ndo_gain:g}", "ndo", ndo_gain),
        ObserverChoice("momentum K=45", "momentum", 45.0),
        ObserverChoice("DOB Q2 w=45", "dob2", 45.0),
    )


def _arm_study(name: str, robot: str, frame: str, nv: int, seed: int) -> StudySpec:
    ripple = SinusoidalRipple((1.0,) * nv, (0.25,) * nv, tuple(float(i) for i in range(nv)))
    base = Scenario(
        name=f"{name} study", robot=robot, ripples=(ripple,), duration=3.0, tip_frame=frame
    )
    return StudySpec(
        name,
        base,
        _observers(100.0),
        coulomb=Range(0.0, 2.0),
        viscous=Range(0.0, 1.0),
        payload=Range(0.0, 2.0),
        payload_frame=frame,
        seed=seed,
    )


def preset(robot: str = "arm3r", seed: int = 0) -> StudySpec:
    """The study of ``robot``: ``"arm3r"``, ``"panda"`` (the arm without its fingers), or any
    URDF path or name ``load_model`` takes (module docstring).

    Raises:
        UnknownRobotError, ModelNotFoundError, UrdfError, ModelError: as ``load_model``.
    """
    path = os.fspath(robot).endswith((".urdf", ".xml")) or os.sep in os.fspath(robot)
    if not path:
        robot = robot_name(robot)
    if robot == "arm3r":
        base = dataclasses.replace(RIPPLE, name="arm3r study", duration=3.0)
        return StudySpec("arm3r", base, _observers(50.0), payload=Range(0.0, 3.0), seed=seed)
    if robot == "panda":
        return _arm_study("panda", "panda_arm", "panda_hand_tcp", 7, seed)
    model = as_model(robot)
    frame = "tip" if model.existFrame("tip") else model.frames[len(model.frames) - 1].name
    name = Path(robot).stem if path else robot
    return _arm_study(name, os.fspath(robot), frame, model.nv, seed)
