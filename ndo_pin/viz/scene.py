"""``Scene``: robots, tip paths, markers and force arrows in meshcat, live or recorded.

A scene always records what it draws, so it can be written as a self-contained HTML page at
any moment. With ``live=True`` it also starts a meshcat server on 127.0.0.1 and streams every
command to the browsers connected to :attr:`Scene.url`; :meth:`Scene.close` (or leaving the
``with`` block) stops that server. Nothing here waits for a browser.
"""

from __future__ import annotations

import os
from collections.abc import Mapping

import meshcat
import meshcat.animation as mca
import meshcat.geometry as mg
import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike
from pinocchio.visualize import MeshcatVisualizer

from ndo_pin.errors import InvalidInputError
from ndo_pin.viz import animation as frames
from ndo_pin.viz import shapes
from ndo_pin.viz.arrows import arrow_scale_text, draw_arrows
from ndo_pin.viz.floor import floor_object
from ndo_pin.viz.geometry import VisualRobot, check_configurations, load_visual, main_color
from ndo_pin.viz.page import LegendEntry
from ndo_pin.viz.palette import PALETTE, default_color
from ndo_pin.viz.recording import RecordingWindow
from ndo_pin.viz.scene_output import SceneOutput
from ndo_pin.viz.server import LiveServer

__all__ = ["PALETTE", "Scene", "default_color"]

# A path's tube costs ~290 B per point in the page; 400 points draw a 10 s curve smoothly.
_MAX_PATH_POINTS = 400
_VISUAL = pin.GeometryType.VISUAL


class Scene(SceneOutput):
    """A meshcat scene with robots, coloured tip paths and animations.

    Args:
        live: start a meshcat server (127.0.0.1 only) and stream the scene to it.
        port: the live server's HTTP port; None takes the first free port from 7000.
        background: (top, bottom) colours of the background gradient.

    Raises:
        ViewerPortInUseError: ``port`` is taken (live only).
    """

    def __init__(
        self,
        live: bool = False,
        port: int | None = None,
        *,
        background: tuple[str, str] = ("#ffffff", "#cfd5de"),
    ) -> None:
        self._server = LiveServer(port) if live else None
        self._window = RecordingWindow(self._server)
        self.viewer = meshcat.Visualizer(window=self._window)
        self._robots: dict[str, tuple[MeshcatVisualizer, VisualRobot]] = {}
        self._legend: dict[str, LegendEntry] = {}
        self._extent: list[np.ndarray] = []
        self._clouds = 0
        self._camera: tuple[list[float], list[float]] | None = None
        self._t0 = 0.0
        # meshcat's gradient texture renders black with this three.js build and SwiftShader;
        # a transparent canvas over the page's own (CSS) background looks the same everywhere.
        self._background = (shapes.color_hex(background[0]), shapes.color_hex(background[1]))
        self.viewer["/Background"].set_property("visible", False)
        # meshcat's 20 m line grid is drawn off the floor in oblique views (``floor``).
        self.viewer["/Grid"].set_object(*floor_object())

    # -- lifetime -------------------------------------------------------------------------
    def __enter__(self) -> Scene:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """Stop the live server, if any (idempotent). The recorded scene stays usable."""
        if self._server is not None:
            self._server.close()
            self._window.live = None

    @property
    def url(self) -> str | None:
        """The live viewer's address (http://127.0.0.1:PORT/static/); None if not live or closed."""
        return self._server.web_url if self._window.live is not None else None

    @property
    def server(self) -> LiveServer | None:
        """The live meshcat server (its ``zmq_url`` takes commands); None if not live."""
        return self._server

    @property
    def legend(self) -> tuple[LegendEntry, ...]:
        """Labelled colours of everything drawn, in the order added."""
        return tuple(self._legend.values())

    # -- robots -----------------------------------------------------------------------------
    def add_robot(
        self,
        robot: str | os.PathLike | pin.Model | VisualRobot = "arm3r",
        name: str = "robot",
        *,
        label: str | None = None,
        color: str | None = None,
        opacity: float = 1.0,
    ) -> VisualRobot:
        """Draw a robot at its neutral configuration.

        Args:
            robot: anything :func:`ndo_pin.viz.load_visual` accepts.
            name: key for :meth:`display` and :meth:`animate`.
            label: legend text (default: no legend entry).
            color: one colour for all its shapes (default: the model's own colours).
            opacity: in (0, 1]; below 1 draws a see-through "ghost".

        Returns:
            The model and visual geometry used.
        """
        if not 0.0 < opacity <= 1.0:
            raise InvalidInputError(f"expected opacity in (0, 1], got {opacity!r}")
        visual = load_visual(robot)
        rgba = None
        if color is not None or opacity < 1.0:
            rgba = shapes.color_rgba(color if color is not None else "#9aa0a8", opacity)
        viz = MeshcatVisualizer(visual.model, None, visual.visual_model)
        viz.initViewer(viewer=self.viewer)
        viz.loadViewerModel(rootNodeName=shapes.node_name(name), visual_color=rgba)
        self._robots[name] = (viz, visual)
        if label is not None:
            shown = color or main_color(visual)
            self._legend[f"robot:{name}"] = LegendEntry(label, shapes.color_hex(shown), "robot")
        self.display(pin.neutral(visual.model), name)
        return visual

    def _robot(self, name: str) -> tuple[MeshcatVisualizer, VisualRobot]:
        if name not in self._robots:
            raise InvalidInputError(
                f"expected a robot added as one of {list(self._robots)}, got {name!r}"
            )
        return self._robots[name]

    def _check_q(self, name: str, q: ArrayLike, rows: int | None) -> np.ndarray:
        return check_configurations(self._robot(name)[1].model, q, rows, f"q for {name!r}")

    def display(self, q: ArrayLike, name: str = "robot", *, fit: bool = True) -> None:
        """Place robot ``name`` at configuration ``q`` (nq,) [rad or m].

        Args:
            fit: count this pose in what :meth:`fitted_camera` frames; a live view placing
                the robot many times a second passes False, so the scene does not grow.
        """
        viz, _ = self._robot(name)
        viz.display(self._check_q(name, q, None))
        if fit:
            placed = np.array([M.translation for M in viz.visual_data.oMg]).reshape(-1, 3)
            self._extent.append(placed)

    # -- paths --------------------------------------------------------------------------------
    def add_path(
        self, name: str, points: ArrayLike, color: str | None = None, radius: float = 0.012
    ) -> str:
        """Draw a polyline through ``points`` (N, 3) [m] as a tube of ``radius`` [m].

        Args:
            name: legend label, e.g. "desired", "with NDO".
            color: "#rrggbb" (default: :func:`default_color` of ``name``).

        Returns:
            The colour used ("#rrggbb").
        """
        array = shapes.as_points(points, f"path {name!r}")
        if not (np.isfinite(radius) and radius > 0.0):
            raise InvalidInputError(f"expected a path radius > 0 [m], got {radius!r}")
        shown = shapes.color_hex(color or default_color(name, len(self._legend)))
        vertices, faces = shapes.tube_mesh(shapes.decimate(array, _MAX_PATH_POINTS), radius)
        material = mg.MeshBasicMaterial(color=shapes.color_int(shown))  # unlit: legend colour
        self.viewer[f"paths/{shapes.node_name(name)}"].set_object(
            mg.TriangularMeshGeometry(vertices, faces), material
        )
        self._legend[f"path:{name}"] = LegendEntry(name, shown, "path")
        self._extent.append(array)
        return shown

    def add_points(
        self, name: str, points: ArrayLike, color: str | None = None, size: float = 0.012
    ) -> str:
        """Draw ``points`` (N, 3) [m] as dots ``size`` [m] across (e.g. contact candidates).

        Args:
            name: legend label; points added under one name share its entry.
            color: "#rrggbb" (default: :func:`default_color` of ``name``).

        Returns:
            The colour used ("#rrggbb").
        """
        array = shapes.as_points(points, f"points {name!r}")
        if not (np.isfinite(size) and size > 0.0):
            raise InvalidInputError(f"expected a point size > 0 [m], got {size!r}")
        entry = self._legend.get(f"points:{name}")
        shown = entry.color if entry else shapes.color_hex(
            color or default_color(name, len(self._legend)))  # fmt: skip
        rgb = np.tile(np.array(shapes.color_rgba(shown)[:3], dtype=np.float32), (len(array), 1))
        node = f"points/{shapes.node_name(name)}/{self._clouds}"
        self._clouds += 1
        self.viewer[node].set_object(
            mg.PointCloud(array.T.astype(np.float32), rgb.T, size=float(size))
        )
        self._legend[f"points:{name}"] = LegendEntry(name, shown, "marker")
        self._extent.append(array)
        return shown

    def _series_color(self, name: str) -> str:
        entry = self._legend.get(f"path:{name}") or self._legend.get(f"arrow:{name}")
        return entry.color if entry else shapes.color_hex(default_color(name, len(self._legend)))

    # -- animation ----------------------------------------------------------------------------
    def animate(
        self,
        times: ArrayLike,
        q: ArrayLike | Mapping[str, ArrayLike],
        *,
        markers: Mapping[str, ArrayLike] | None = None,
        arrows: Mapping[str, tuple[ArrayLike, ArrayLike]] | None = None,
        arrow_scale: float | None = None,
        arrow_unit: str = "N",
        fps: float = 30.0,
        loop: bool = True,
        play: bool = True,
    ) -> int:
        """Animate robots (and markers, arrows) over sample times ``times`` (N,) [s].

        Args:
            q: configurations (N, nq) of the only robot, or {robot name: (N, nq)}.
            markers: {path name: (N, 3) [m]}: a sphere in the path's colour moving along it.
            arrows: {label: (origins (N, 3) [m], vectors (N, 3))}, e.g. tip forces [N].
            arrow_scale: drawn length per unit of the vectors [m/N]; default: 1 cm per a
                round number of units, the longest arrow at most 0.4 m. The legend states it.
            arrow_unit: the vectors' unit, for the legend's scale ("N").
            fps: key frames per second of motion [Hz]; samples are picked, not interpolated.
            loop: repeat the animation; play: start it immediately.

        Returns:
            The number of key frames.
        """
        t = frames.check_times(times)
        motions = q if isinstance(q, Mapping) else {self._only_robot(): q}
        checked = {name: self._check_q(name, value, len(t)) for name, value in motions.items()}
        picked = frames.frame_indices(t, float(fps))
        key_times = t[picked] - t[0]
        animation = mca.Animation(default_framerate=fps)
        for name, qs in checked.items():
            viz, visual = self._robot(name)
            objects = visual.visual_model.geometryObjects
            nodes = [viz.getViewerNodeName(obj, _VISUAL) for obj in objects]
            origins = frames.add_robot_frames(
                animation, self.viewer, nodes, visual, qs[picked], key_times, fps
            )
            self._extent.append(np.reshape(origins, (-1, 3)))  # (0, 3): nothing drawn
        for name, points in (markers or {}).items():
            path = shapes.as_points(points, f"marker {name!r}", rows=len(t))[picked]
            node, color = shapes.node_name(name), shapes.color_int(self._series_color(name))
            frames.add_marker(animation, self.viewer, node, color, path, key_times, fps)
        if arrows:
            colors, scale = draw_arrows(
                self.viewer, animation, arrows, len(t), picked, key_times, fps,
                self._series_color, arrow_scale,
            )  # fmt: skip
            for name, color in colors.items():
                self._legend[f"arrow:{name}"] = LegendEntry(name, color, "arrow")
            self._legend["note:arrow scale"] = LegendEntry(
                arrow_scale_text(scale, arrow_unit), "", "note"
            )
        self.viewer.set_animation(animation, play=play, repetitions=10**6 if loop else 1)
        self._t0 = float(t[0])
        return len(picked)

    def _only_robot(self) -> str:
        if len(self._robots) != 1:
            raise InvalidInputError(
                f"expected q as {{robot name: (N, nq)}} for robots {list(self._robots)},"
                " got a single array"
            )
        return next(iter(self._robots))
