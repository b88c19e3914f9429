"""What leaves a ``Scene``: its camera, its self-contained HTML page, its Jupyter cell.

Mixed into ``Scene`` (``ndo_pin.viz.scene``), whose state it reads: the meshcat ``viewer``,
the recording window and live server, the legend, the drawn points (for a fitted camera),
the chosen camera, the animation's start time [s] and the background colours. Positions
are in the world frame [m].
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike

from ndo_pin.viz import shapes
from ndo_pin.viz.camera import fit_camera, to_meshcat_camera
from ndo_pin.viz.inline import live_iframe, static_iframe
from ndo_pin.viz.page import page_html

__all__ = ["SceneOutput"]


class SceneOutput:
    """``set_camera``, ``fitted_camera``, ``static_html``, ``save_html``, ``jupyter_cell``."""

    def set_camera(self, position: ArrayLike, target: ArrayLike = (0.0, 0.0, 0.0)) -> None:
        """Place the camera at ``position`` looking at ``target`` (world frame, [m]).

        The HTML page honours both. The live viewer orbits meshcat's origin, so there only
        the position is set (exact when ``target`` is the origin).
        """
        pos = shapes.as_points(np.atleast_2d(position), "camera position", rows=1)[0]
        aim = shapes.as_points(np.atleast_2d(target), "camera target", rows=1)[0]
        self._camera = (pos.tolist(), aim.tolist())
        if self._server is not None:
            self.viewer["/Cameras/default/rotated/<object>"].set_property(
                "position", to_meshcat_camera(pos)
            )

    def fitted_camera(
        self, direction: ArrayLike = (0.55, -1.0, 0.45)
    ) -> tuple[list[float], list[float]]:
        """A camera (position, target) [m] that frames everything drawn, seen from ``direction``."""
        points = np.vstack(self._extent) if self._extent else np.zeros((1, 3))
        return fit_camera(points, direction)

    def static_html(self, title: str = "ndo_pin") -> str:
        """The scene as a self-contained HTML page (opens offline in any browser)."""
        return page_html(
            self._window.record.commands(),
            title=title,
            legend=list(self._legend.values()),
            camera=self._camera or self.fitted_camera(),
            t0=self._t0,
            animated=self._window.record.has_animation,
            background=self._background,
        )

    def save_html(self, path: str | os.PathLike, title: str = "ndo_pin") -> Path:
        """Write :meth:`static_html` to ``path`` (parent folders are created)."""
        out = Path(path)
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(self.static_html(title), encoding="utf-8")
        return out

    def jupyter_cell(self, height: int = 480, title: str = "ndo_pin"):
        """Show the scene inline in Jupyter.

        Live scenes embed the live viewer (the browser must reach 127.0.0.1, i.e. run on the
        same machine); recorded scenes embed the static page, which works anywhere.
        """
        from IPython.display import HTML

        if self._server is not None and self._window.live is not None:
            return HTML(live_iframe(self.url, self._legend.values(), height))
        return HTML(static_iframe(self.static_html(title), height))
