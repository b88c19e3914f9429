"""Contacts localized on the arm: ``Contact``'s fields, ``detect_contacts(localize=...)``,
contacts.csv, and the quiet window's noise (issue 23: the wiring around ndo_pin.contact).

Truth: a Panda held exactly still and pushed at known points of its collision surface
(tests/_pushed.py: the logged torque is G(q) − J_pᵀ F during a push), the residual from the
momentum observer over that log."""

from __future__ import annotations

import math

import numpy as np
import pytest
from _pushed import held_log, surface_push
from numpy.testing import assert_allclose

import ndo_pin
from ndo_pin.contact.results import SIGMA_FLOOR
from ndo_pin.errors import InvalidInputError
from ndo_pin.residual import detect_contacts
from ndo_pin.residual.contacts_csv import COLUMNS, read_contacts_csv, write_contacts_csv
from ndo_pin.residual.event import Contact
from ndo_pin.residual.localized import quiet_noise, where_text

POSE = np.array([0.0, -0.6, 0.0, -2.2, 0.0, 1.7, 0.8])
LINKS = ("panda_link5", "panda_link6", "panda_link7", "panda_hand")


@pytest.fixture(scope="module")
def panda():
    from ndo_pin.contact import contact_surfaces

    model = ndo_pin.load_model("panda_arm")
    return model, contact_surfaces(model)


@pytest.fixture(scope="module")
def pushed(panda):
    model, surfaces = panda
    rng = np.random.default_rng(5)
    pushes = []
    for i, link in enumerate(LINKS):
        candidates = np.flatnonzero(surfaces.link == surfaces.links.index(link))
        pushes.append(surface_push(model, surfaces, POSE, int(rng.choice(candidates)),
                                   float(rng.uniform(10.0, 25.0)), 1.5 + i, 1.9 + i))  # fmt: skip
    log = held_log(model, POSE, pushes, duration=1.5 + len(pushes) + 0.3, seed=3)
    estimate = ndo_pin.estimate(ndo_pin.MomentumObserver(model, 45.0), log)
    found = detect_contacts(estimate, model=model, log=log, localize=True)
    return pushes, log, estimate, found


def test_a_contact_is_unlocalized_by_default():
    c = Contact(1.0, 1.5, 1.2, np.zeros(3), (False,) * 3, 1, "j2")
    assert c.link is None and c.localization is None
    assert c.point.shape == c.force.shape == (3,)
    assert np.all(np.isnan(c.point)) and np.all(np.isnan(c.force))
    assert math.isnan(c.misfit) and math.isnan(c.spread)
    with pytest.raises(ValueError):
        c.point[0] = 1.0  # read-only, as peak and tare


def test_a_point_given_as_a_list_is_kept_as_an_array():
    c = Contact(1.0, 1.5, 1.2, np.zeros(3), (False,) * 3, 1, "j2", point=[1, 2, 3])
    assert_allclose(c.point, [1.0, 2.0, 3.0], rtol=0, atol=0)
    assert c.point.dtype == float and not c.point.flags.writeable


def test_each_push_is_found_on_its_link_near_its_point(pushed):
    pushes, _, _, found = pushed
    assert len(found) == len(pushes)
    for c, push in zip(found, pushes, strict=True):
        assert c.link == push.link
        assert np.linalg.norm(c.point - push.point) < 0.01, c.link  # the goal: 1 cm
        # the force at the residual's peak: the push itself, the observer's lag settled
        assert_allclose(np.linalg.norm(c.force), np.linalg.norm(push.force), rtol=0.05)
        assert c.spread >= 0.0 and np.isfinite(c.misfit)
        assert c.localization is not None and c.localization.link == c.link


def test_localizing_keeps_the_events_of_the_detector(pushed):
    _, _, estimate, found = pushed
    plain = detect_contacts(estimate)
    assert [(c.start, c.end, c.joint) for c in plain] == [(c.start, c.end, c.joint) for c in found]


def test_a_frame_still_gives_the_wrench_besides(pushed, panda):
    _, log, estimate, _ = pushed
    found = detect_contacts(estimate, model=panda[0], log=log, frame="panda_hand",
                            localize=panda[1])  # fmt: skip
    assert all(c.wrench is not None and c.link is not None for c in found)


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"localize": True}, "expected model and log with localize=True"),
        ({"localize": "yes"}, "expected localize as True, False or ContactSurfaces, got 'yes'"),
        ({"frame": "panda_hand"}, "expected model, log and frame together"),
    ],
)
def test_bad_localize_arguments_are_refused(pushed, options, message):
    with pytest.raises(InvalidInputError, match=message):
        detect_contacts(pushed[2], **options)


def test_the_quiet_noise_is_the_spread_about_the_trend():
    rng = np.random.default_rng(0)
    t = np.arange(5000) * 1e-3
    noise = rng.normal(0.0, [0.05, 0.02], (len(t), 2))
    f_hat = np.array([1.0, -3.0]) + np.outer(t, [0.4, -2.0]) + noise  # a drift is no noise
    sigma = quiet_noise(t, f_hat, (0.0, 5.0))
    # the sample standard deviation of 5000 draws: within 3 % (≈ 3/√(2·5000) = 2.1 %)
    assert_allclose(sigma, [0.05, 0.02], rtol=0.03)
    assert_allclose(quiet_noise(t, np.outer(t, [1.0, 2.0]), (0.0, 5.0)), SIGMA_FLOOR, rtol=0)
    with pytest.raises(InvalidInputError, match="expected at least 3 samples in the quiet"):
        quiet_noise(t, f_hat, (9.0, 10.0))


def test_contacts_csv_round_trips(tmp_path, pushed):
    found = pushed[3]
    plain = Contact(0.5, 0.7, 0.6, np.array([0.1, -0.2]), (True, False), 0, "joint1")
    path = write_contacts_csv(tmp_path / "contacts.csv", [*found, plain])
    lines = path.read_text(encoding="utf-8").splitlines()
    assert lines[0] == ",".join(COLUMNS)
    assert lines[0].startswith("start [s],end [s],joint,peak [N·m],link,x [m],y [m],z [m],fx [N]")
    assert lines[-1] == "0.5,0.7,joint1,0.1,,nan,nan,nan,nan,nan,nan,nan,nan"
    rows = read_contacts_csv(path)
    for row, c in zip(rows, found, strict=False):
        assert (row.start, row.end, row.joint, row.link) == (c.start, c.end, c.joint_name, c.link)
        assert_allclose(row.point, c.point, rtol=0, atol=0)  # repr: every bit
        assert_allclose(row.force, c.force, rtol=0, atol=0)
        assert row.peak == float(c.peak[c.joint]) and row.spread == c.spread
    assert rows[-1].link is None and np.all(np.isnan(rows[-1].point))


def test_a_foreign_csv_is_refused_with_its_row_and_column(tmp_path):
    bad = tmp_path / "c.csv"
    bad.write_text("start,end\n1,2\n", encoding="utf-8")
    with pytest.raises(InvalidInputError, match="expected the header"):
        read_contacts_csv(bad)
    bad.write_text(",".join(COLUMNS) + "\n1,2,j,x,,1,2,3,4,5,6,7,8\n", encoding="utf-8")
    with pytest.raises(InvalidInputError, match=r"row 2, column 'peak \[N·m\]': expected a nu"):
        read_contacts_csv(bad)


def test_the_printed_line_names_the_link_point_force_and_spread(pushed):
    c = pushed[3][0]
    x, y, z = c.point
    text = where_text(c)
    assert text.startswith(f"on {c.link} at ({x:.3f}, {y:.3f}, {z:.3f}) m, ")
    assert f"{np.linalg.norm(c.force):.1f} N, spread {100 * c.spread:.1f} cm" in text
    beyond = Contact(0.5, 0.7, 0.6, np.zeros(2), (True, False), 0, "joint1")
    assert where_text(beyond).startswith("beyond point localization")
