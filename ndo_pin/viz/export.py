"""One simulated case as a self-contained HTML page, drawn from plain arrays.

``export_case_html`` takes times, joint paths, tip paths and optional force arrows; it knows
nothing about simulations (``ndo_pin.reproduction.pages`` feeds it ``reproduce``'s runs).
The page opens offline in any browser: meshcat's viewer script and the scene are inlined.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from ndo_pin.viz.geometry import VisualRobot
from ndo_pin.viz.scene import Scene

__all__ = ["GHOST_COLOR", "GHOST_OPACITY", "export_case_html"]

GHOST_COLOR = "#8a9099"
GHOST_OPACITY = 0.35


def _force_origin(tip_paths: Mapping[str, np.ndarray], rows: int) -> np.ndarray | None:
    """The tip path the force arrows start from: "with NDO" if given, else the first full one."""
    full = {name: p for name, p in tip_paths.items() if p.shape == (rows, 3)}
    for name, points in full.items():
        if "with ndo" in name.lower() and "without" not in name.lower():
            return points
    return next(iter(full.values()), None)


def export_case_html(
    model: str | os.PathLike | pin.Model | VisualRobot,
    t: ArrayLike,
    q_with: ArrayLike,
    q_without: ArrayLike | None,
    tip_paths: Mapping[str, ArrayLike],
    path: str | os.PathLike,
    *,
    colors: Mapping[str, str] | None = None,
    forces: Mapping[str, ArrayLike] | None = None,
    force_scale: float | None = None,
    title: str = "ndo_pin",
    fps: float = 30.0,
) -> Path:
    """Write one case's animation and tip trajectories as an offline HTML page.

    The arm controlled with the NDO is drawn solid, the arm without it as a grey ghost; each
    tip path is a coloured tube with a marker riding along it; optional force arrows start at
    the "with NDO" tip path. No server is started and no network is needed to view the page.

    Args:
        model: the robot (anything :func:`ndo_pin.viz.load_visual` accepts; a
            ``pinocchio.Model`` gets its meshes from the robot of the same name).
        t: sample times (N,) [s].
        q_with: joint configurations with the NDO (N, nq) [rad].
        q_without: joint configurations without it (N, nq) [rad], or None.
        tip_paths: {label: (N, 3) or (M, 3) tip positions [m]}; e.g. "desired", "with NDO",
            "without NDO" (these labels get fixed colours). Paths with N rows get a marker.
        path: output file; parent folders are created.
        colors: {label: "#rrggbb"} overriding the default colours.
        forces: {label: (N, 3) [N]}, e.g. "true tip force", "estimated tip force".
        force_scale: drawn arrow length per newton [m/N]; None makes the longest 0.4 m.
        title: page title and legend heading.
        fps: key frames per second [Hz].

    Returns:
        The path written.

    Raises:
        InvalidInputError: shapes that do not match the model or each other, non-finite values.
    """
    colors = dict(colors or {})
    times = np.asarray(t, dtype=float)
    scene = Scene()
    scene.add_robot(model, "with_ndo", label="arm with NDO")
    motions = {"with_ndo": q_with}
    if q_without is not None:
        scene.add_robot(
            model, "without_ndo", label="arm without NDO", color=GHOST_COLOR, opacity=GHOST_OPACITY
        )
        motions["without_ndo"] = q_without
    paths = {name: np.asarray(p, dtype=float) for name, p in tip_paths.items()}
    for name, points in paths.items():
        scene.add_path(name, points, colors.get(name))
    markers = {name: p for name, p in paths.items() if p.shape == (times.size, 3)}
    arrows = None
    if forces:
        origin = _force_origin(paths, times.size)
        if origin is None:
            origin = np.zeros((times.size, 3))
        arrows = {name: (origin, vectors) for name, vectors in forces.items()}
    scene.animate(times, motions, markers=markers, arrows=arrows, arrow_scale=force_scale, fps=fps)
    return scene.save_html(path, title=title)
