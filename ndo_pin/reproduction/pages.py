"""``reproduce``'s meshcat pages: one self-contained ``<case>.html`` per case.

Each page holds the arm with the NDO (solid) and without it (grey ghost), the desired and both
actual tip paths, the true and estimated disturbance as tip-force arrows, a legend and a time
slider; it opens offline in any browser (drawn by ``ndo_pin.viz.export_case_html``). A 10 s
case at 20 key frames per second is 1.84 MB: meshcat's viewer script 0.85 MB, the three
400-point tubes and 201 frames of two arms, two markers and two arrows the rest (base64).
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ndo_pin.errors import InvalidInputError
from ndo_pin.reproduction.cases import CaseResult
from ndo_pin.sim.results import SimulationResult
from ndo_pin.viz.export import export_case_html
from ndo_pin.viz.forces import equivalent_tip_force
from ndo_pin.viz.geometry import VisualRobot, load_visual

__all__ = ["CASE_PAGE_FPS", "ESTIMATED_FORCE", "TRUE_FORCE", "write_case_pages"]

_FORCE_LENGTH = 0.5  # [m]: drawn length of the 95th-percentile true force; spikes overshoot
CASE_PAGE_FPS = 20.0  # [Hz]: the cases move at 0.1–0.25 Hz; 201 key frames per 10 s run
TRUE_FORCE = "true f_dis as tip force"
ESTIMATED_FORCE = "estimated f̂ as tip force"


def _case_forces(robot: VisualRobot, run: SimulationResult) -> dict[str, np.ndarray] | None:
    """True and estimated disturbance of ``run`` as tip forces [N], if the model has a tip."""
    if not robot.model.existFrame("tip") or not np.all(np.isfinite(run.f_hat)):
        return None
    return {
        TRUE_FORCE: equivalent_tip_force(robot.model, run.q, run.f_dis),
        ESTIMATED_FORCE: equivalent_tip_force(robot.model, run.q, run.f_hat),
    }


def write_case_pages(
    cases: Mapping[str, CaseResult],
    sweep: Iterable[Any],
    out_dir: str | os.PathLike,
    *,
    fps: float = CASE_PAGE_FPS,
    forces: bool = True,
) -> list[Path]:
    """Write ``<case>.html`` per case into ``out_dir``: an ``OutputWriter`` of ``reproduce``.

    Args:
        cases: {case name: ``CaseResult``}; its ``with_ndo`` and
            ``without`` runs (``SimulationResult``) give time, q, tip and tip_desired, its
            ``scenario`` the robot and the title.
        sweep: the payload sweep rows (unused: the sweep has no motion to show).
        out_dir: the folder (created if missing).
        fps: key frames per second [Hz].
        forces: draw f_dis and f̂ of the run with the NDO as tip-force arrows.

    Returns:
        The pages written, in the order of ``cases``.

    Raises:
        InvalidInputError: a case name that is not a plain file name, runs that do not match.
    """
    del sweep
    out = Path(out_dir)
    written = []
    for name, case in cases.items():
        if not name or Path(name).name != name or name.startswith("."):
            raise InvalidInputError(f"expected a case name usable as a file name, got {name!r}")
        with_ndo, without = case.with_ndo, case.without
        robot = load_visual(case.scenario.robot)
        paths = {
            "desired": with_ndo.tip_desired,
            "with NDO": with_ndo.tip,
            "without NDO": without.tip,
        }
        arrows = _case_forces(robot, with_ndo) if forces else None
        scale = None
        if arrows:
            typical = float(np.percentile(np.linalg.norm(arrows[TRUE_FORCE], axis=1), 95))
            scale = _FORCE_LENGTH / typical if typical > 0.0 else None
        page = export_case_html(
            robot, with_ndo.time, with_ndo.q, without.q, paths, out / f"{name}.html",
            forces=arrows, force_scale=scale, title=case.scenario.title, fps=fps,
        )  # fmt: skip
        written.append(page)
    return written
