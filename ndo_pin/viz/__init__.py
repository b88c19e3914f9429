"""Meshcat visualisation: robots, tip trajectories and animations, live or as offline pages.

The only part of ndo_pin that imports meshcat. ``Scene`` draws into a recorded scene (always)
and a live meshcat server on 127.0.0.1 (``Scene(live=True)``); ``export_case_html`` writes one
simulated case, given as arrays, as a self-contained HTML page (``ndo_pin.reproduction.pages``
writes one per case of ``reproduce``). Nothing here imports the simulation.
"""

import warnings

try:
    with warnings.catch_warnings():  # meshcat 0.3.2 imports a module pyzmq deprecates
        warnings.simplefilter("ignore", DeprecationWarning)
        import meshcat  # noqa: F401
except ImportError as exc:  # pragma: no cover - meshcat is a core dependency
    raise ImportError(
        "ndo_pin.viz needs the 'meshcat' package (>= 0.3.2): pip install 'meshcat>=0.3.2'"
    ) from exc

from ndo_pin.viz.export import export_case_html
from ndo_pin.viz.geometry import VisualRobot, load_visual, stick_figure
from ndo_pin.viz.page import LegendEntry
from ndo_pin.viz.scene import PALETTE, Scene, default_color
from ndo_pin.viz.server import LiveServer, ViewerError, ViewerPortInUseError

__all__ = [
    "PALETTE",
    "LegendEntry",
    "LiveServer",
    "Scene",
    "ViewerError",
    "ViewerPortInUseError",
    "VisualRobot",
    "default_color",
    "export_case_html",
    "load_visual",
    "stick_figure",
]
