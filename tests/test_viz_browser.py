"""The exported case page rendered by a real browser: headless Chromium, WebGL in SwiftShader.

The page of a short ripple run is opened offline (file://, fresh profile, no network) at two
animation times; each screenshot must show the arm (the URDF's blue links) and the three tip
paths in their legend colours, and the two frames must differ because the arm moved. The
legend column is hidden so that only the 3D view can supply those colours.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from PIL import Image

import ndo_pin.sim as sim
from ndo_pin.reproduction import run_case
from ndo_pin.reproduction.pages import write_case_pages
from ndo_pin.viz import PALETTE, Scene
from ndo_pin.viz.browser import find_chromium, screenshot

pytestmark = pytest.mark.skipif(
    find_chromium() is None,
    reason="no Chromium on PATH (chromium, chromium-browser, google-chrome) or $NDO_CHROMIUM;"
    " Debian: apt-get install chromium (.ci/run does)",
)

_SIZE = (800, 600)  # [px]
_TIMES = (0.2, 1.8)  # [s after the first frame]
_NEAR = 40.0  # RGB distance counted as "that colour" (edges are antialiased) [0–255]


def _rgb(hex_color: str) -> np.ndarray:
    return np.array([int(hex_color[i : i + 2], 16) for i in (1, 3, 5)], dtype=float)


def _pixels_near(image: np.ndarray, hex_color: str) -> int:
    return int((np.linalg.norm(image - _rgb(hex_color), axis=2) < _NEAR).sum())


def _arm_pixels(image: np.ndarray) -> int:
    """Pixels of the lit blue links (0.2, 0.4, 0.8): blue well above red and green."""
    r, g, b = image[..., 0], image[..., 1], image[..., 2]
    return int(((b > r + 60) & (b > g + 30)).sum())


@pytest.fixture(scope="module")
def frames(tmp_path_factory):
    folder = tmp_path_factory.mktemp("browser")
    case = run_case(sim.RIPPLE, duration=2.0)
    (page,) = write_case_pages({"ripple": case}, [], folder)
    shots = []
    for t in _TIMES:
        png = screenshot(page, folder / f"ripple_{t}.png", time=t, legend=False, size=_SIZE)
        shots.append(np.asarray(Image.open(png).convert("RGB"), dtype=float))
    return shots


@pytest.mark.parametrize("index", range(len(_TIMES)))
def test_frame_is_drawn_with_the_arm_and_the_three_tip_paths(frames, index):
    image = frames[index]
    assert image.shape == (_SIZE[1], _SIZE[0], 3)
    # Not blank: a white or black (failed WebGL) frame has no spread and one dominant colour.
    assert image.std() > 10.0
    _, counts = np.unique(image.reshape(-1, 3), axis=0, return_counts=True)
    assert counts.max() < 0.5 * image.shape[0] * image.shape[1]
    # Measured at t = 0.2 s / 1.8 s: arm 10 571 / 7 314 px; desired 172 / 280, with NDO
    # 138 / 176, without NDO 853 / 1 190 (the paths are short after 2 s); with the paths left
    # out, 0, 0 and 6 px.
    assert _arm_pixels(image) > 3000
    for label in ("desired", "with NDO", "without NDO"):
        assert _pixels_near(image, PALETTE[label]) > 50, label


def test_the_arm_moves_between_the_two_times(frames):
    first, second = frames
    changed = (np.abs(first - second).max(axis=2) > 30.0).sum()
    assert changed > 2000  # measured 16 639 of 480 000 px
    assert _arm_pixels(first) != _arm_pixels(second)


def test_the_live_viewer_shows_what_was_streamed_to_it(tmp_path):
    run = sim.simulate(sim.RIPPLE, duration=1.0)
    with Scene(live=True) as scene:
        scene.add_robot("arm3r", "arm")
        scene.add_path("desired", run.tip_desired)
        scene.set_camera([3.0, -3.0, 2.0])
        png = screenshot(scene.url, tmp_path / "live.png", size=_SIZE)
    image = np.asarray(Image.open(png).convert("RGB"), dtype=float)
    assert _arm_pixels(image) > 300
    assert _pixels_near(image, PALETTE["desired"]) > 20


def test_a_meshed_robot_renders(tmp_path):
    scene = Scene()
    robot = scene.add_robot("ur5", "ur5")
    q = pin.neutral(robot.model)
    q[1:3] = [-1.0, 1.2]  # shoulder up, elbow bent: every link in view
    scene.display(q, "ur5")
    page = scene.save_html(tmp_path / "ur5.html")
    image = np.asarray(
        Image.open(screenshot(page, tmp_path / "ur5.png", legend=False, size=_SIZE)).convert("RGB"),
        dtype=float,
    )
    # UR5's Collada links are dark grey and black (measured: ~25 000 such pixels here, ~90
    # on the arm3r page, whose links are blue).
    assert (image.max(axis=2) < 110).sum() > 5000


def _project(points, camera, size, fov_deg=75.0):
    """Pixel (column, row) of world points seen by meshcat's perspective camera (z up)."""
    position, target = (np.asarray(v, dtype=float) for v in camera)
    forward = (target - position) / np.linalg.norm(target - position)
    right = np.cross(forward, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    d = np.atleast_2d(points) - position
    depth = d @ forward
    half = np.tan(np.radians(fov_deg) / 2.0)
    x = (d @ right) / (depth * half * size[0] / size[1])
    y = (d @ up) / (depth * half)
    return np.column_stack([(x + 1.0) / 2.0 * size[0], (1.0 - y) / 2.0 * size[1]])


def _darkness(image, pixel, radius=2, around=12):
    """How much darker the darkest pixel within ``radius`` is than the median background
    within ``around`` (the background is a vertical gradient) [0–255]."""
    col, row = (round(float(v)) for v in pixel)
    grey = image.mean(axis=2)
    patch = grey[row - radius : row + radius + 1, col - radius : col + radius + 1]
    local = grey[row - around : row + around + 1, col - around : col + around + 1]
    return float(np.median(local) - patch.min())


@pytest.mark.parametrize("live", [False, True], ids=["page", "live"])
def test_the_floor_grid_lies_at_z_zero(tmp_path, live):
    """A 1 m red square drawn at z = 0 and the 0.5 m floor grid coincide on screen: the grid
    line x = 0.5 m crosses the square's middle, the cells' centres stay clear. (meshcat's own
    line grid drew nothing there: it floated above the base, see ``ndo_pin.viz.floor``.)"""
    s = np.linspace(0.0, 1.0, 60)
    zero, one = np.zeros_like(s), np.ones_like(s)
    square = np.concatenate(
        [
            np.c_[s, zero, zero],
            np.c_[one, s, zero],
            np.c_[1 - s, one, zero],
            np.c_[zero, 1 - s, zero],
        ]
    )
    # An oblique view, as of the case pages; the live viewer orbits the origin.
    camera = ([2.0, -2.2, 1.5], [0.0, 0.0, 0.0])
    with Scene(live=live) as scene:
        scene.add_path("square", square, "#ff0000", radius=0.006)
        scene.set_camera(*camera)
        page = scene.url if live else scene.save_html(tmp_path / "floor.html")
        png = screenshot(page, tmp_path / "floor.png", legend=False, size=_SIZE)
    image = np.asarray(Image.open(png).convert("RGB"), dtype=float)
    # The projection is right: the square's edges are red where it says.
    for corner in _project([[0.5, 0.0, 0.0], [1.0, 0.5, 0.0], [0.5, 1.0, 0.0]], camera, _SIZE):
        col, row = (round(float(v)) for v in corner)
        patch = image[row - 3 : row + 4, col - 3 : col + 4]
        assert _pixels_near(patch, "#ff0000") > 0, corner
    along = np.linspace(0.15, 0.85, 8)
    on_lines = np.concatenate(
        [np.c_[0.5 + 0 * along, along, 0 * along], np.c_[along, 0.5 + 0 * along, 0 * along]]
    )
    for pixel in _project(on_lines, camera, _SIZE):
        assert _darkness(image, pixel) > 25, pixel  # a grid line is there
    for pixel in _project([[0.25, 0.25, 0], [0.75, 0.25, 0], [0.25, 0.75, 0], [0.75, 0.75, 0]],
                          camera, _SIZE):  # fmt: skip
        assert _darkness(image, pixel) < 10, pixel  # the cells are empty
