"""Localized contacts on the pages, and the FR3 drawn with its meshes (issue 23).

The arrows and dots are checked as arrays; the page is rendered in headless Chromium
(WebGL in SwiftShader) at a time inside a push and one after it: the orange force arrow is
there during the push only, the amber consistent candidates stay, and the arm is the FR3's
white meshes (the stick figure is grey and blue-less, a few hundred pixels of it)."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pinocchio as pin
import pytest
from numpy.testing import assert_allclose

import ndo_pin
from ndo_pin.logs import JointLog
from ndo_pin.residual.event import Contact
from ndo_pin.viz.contact_marks import POINTS_COLOR, contact_arrows, localized_only
from ndo_pin.viz.palette import PALETTE

POSE = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
_NEAR = 40.0  # RGB distance counted as "that colour" [0–255]


def _contact(start, end, point, force, samples=None, consistent=None):
    where = SimpleNamespace(samples=samples, consistent=consistent)
    return Contact(start, end, start, np.zeros(7), (False,) * 7, 4, "joint5", link="fr3_link5",
                   point=point, force=force, misfit=1.0, spread=0.02,
                   localization=where)  # fmt: skip


def test_the_arrow_is_the_force_at_the_point_during_the_event_only():
    t = np.arange(0.0, 3.0, 0.1)
    c = _contact(1.0, 1.5, [0.4, 0.1, 0.7], [0.0, -20.0, 0.0])
    unlocalized = Contact(2.0, 2.5, 2.2, np.zeros(7), (False,) * 7, 4, "joint5")
    origins, forces = contact_arrows(t, [c, unlocalized])
    inside = (t >= 1.0) & (t <= 1.5)
    assert_allclose(forces[inside], np.tile([0.0, -20.0, 0.0], (inside.sum(), 1)), atol=0)
    assert_allclose(forces[~inside], 0.0, atol=0)
    assert_allclose(origins, np.tile([0.4, 0.1, 0.7], (len(t), 1)), atol=0)
    assert contact_arrows(t, [unlocalized]) is None
    assert localized_only([c, unlocalized]) == [c]


def test_the_arrow_follows_the_samples_of_the_event():
    t = np.arange(0.0, 2.0, 0.1)
    track = SimpleNamespace(t=np.array([1.0, 1.2]), point=np.array([[0.4, 0, 0.7], [0.4, 0, 0.8]]),
                            force=np.array([[0, 0, -5.0], [0, 0, -9.0]]))  # fmt: skip
    c = _contact(1.0, 1.3, [0.4, 0.0, 0.7], [0.0, 0.0, -9.0], samples=track)
    origins, forces = contact_arrows(t, [c])
    at = np.flatnonzero((t >= 1.0) & (t <= 1.3))  # 1.0, 1.1 → the first sample; 1.2, 1.3
    assert_allclose(forces[at, 2], [-5.0, -9.0, -9.0, -9.0], atol=1e-12)
    assert_allclose(origins[at[-1]], [0.4, 0.0, 0.8], atol=1e-12)


@pytest.fixture(scope="module")
def franky():
    pytest.importorskip("franky_sim", reason="the FR3's meshes come with franky-sim")
    from ndo_pin.models.fr3 import fr3_urdf

    return fr3_urdf().parent / "fr3_clean.urdf"  # franky's URDF: no <visual> in it


def test_frankys_urdf_is_drawn_with_the_fr3s_meshes(franky):
    from ndo_pin.viz import load_visual
    from ndo_pin.viz.fr3 import fr3_visual

    visual = load_visual(franky)
    objects = visual.visual_model.geometryObjects
    assert len(objects) >= 20 and all(obj.meshPath for obj in objects)
    assert {int(obj.parentJoint) for obj in objects} == set(range(8))  # base to hand
    model = ndo_pin.load_model(franky)
    assert len(load_visual(model).visual_model.geometryObjects) == len(objects)
    moved = model.copy()
    moved.jointPlacements[3].translation += np.array([2e-3, 0.0, 0.0])
    assert fr3_visual(moved) is None  # not the FR3's kinematics: no FR3 meshes


def _rgb(hex_color: str) -> np.ndarray:
    return np.array([int(hex_color[i : i + 2], 16) for i in (1, 3, 5)], dtype=float)


def _pixels_near(image: np.ndarray, hex_color: str) -> int:
    return int((np.linalg.norm(image - _rgb(hex_color), axis=2) < _NEAR).sum())


def test_the_page_draws_the_contact_on_the_fr3(franky, tmp_path):
    from PIL import Image

    from ndo_pin.viz.browser import find_chromium, screenshot
    from ndo_pin.viz.log_page import log_page

    if find_chromium() is None:
        pytest.skip("no Chromium on PATH or $NDO_CHROMIUM; Debian: apt-get install chromium")
    model = ndo_pin.load_model(franky)
    t = np.arange(0.0, 3.0, 0.01)
    log = JointLog(t=t, q=np.tile(POSE, (len(t), 1)), dq=np.zeros((len(t), 7)),
                   tau=np.zeros((len(t), 7)), joint_names=tuple(model.names[1:]))  # fmt: skip
    data = model.createData()
    pin.forwardKinematics(model, data, POSE)
    point = data.oMi[5].act(np.array([0.0, 0.06, -0.1]))
    spread = point + np.random.default_rng(0).normal(0.0, 0.02, (150, 3))
    c = _contact(1.0, 1.5, point, [0.0, -20.0, 0.0], consistent=spread)
    page = log_page(model, log, np.zeros((len(t), 7)), tmp_path / "page.html", contacts=[c])
    assert page.stat().st_size < 10e6  # the decimated meshes (37 MB with the full ones)
    shots = {}
    for when in (1.2, 2.5):
        png = screenshot(page, tmp_path / f"at_{when}.png", time=when, legend=False,
                         size=(800, 600))  # fmt: skip
        shots[when] = np.asarray(Image.open(png).convert("RGB"), dtype=float)
    arrow = {when: _pixels_near(image, PALETTE["contact"]) for when, image in shots.items()}
    assert arrow[1.2] > 500 and arrow[2.5] < 0.1 * arrow[1.2], arrow  # during the push only
    assert _pixels_near(shots[2.5], POINTS_COLOR) > 30  # the consistent candidates stay
    white = (shots[2.5].min(axis=2) > 235).sum() - (shots[2.5].min(axis=2) > 250).sum()
    assert white > 2000  # the FR3's lit white shells (the background is 255 or bluish grey)
