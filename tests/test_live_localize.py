"""Contacts localized live (issue 23): pushes at surface points, the FR3's surfaces for
franky's URDF, ``LiveEstimator(localize=...)``, and ``live --sim --sim-pushes 3 --localize``.

The offline replays feed a log through the estimator sample by sample, as a control loop
would: a Panda held exactly still and pushed at known surface points (tests/_pushed.py).
The franky-sim run WAITS ON REAL TIME (about 5 s of start-up and 7 s of holding)."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from _pushed import held_log, surface_push
from numpy.testing import assert_allclose

import ndo_pin
from ndo_pin.errors import InvalidInputError
from ndo_pin.live import LiveEstimator
from ndo_pin.live.pushes import Push, push_dict, push_from_dict
from ndo_pin.live.surface_pushes import body_of, surface_pushes, world_point
from ndo_pin.residual.contacts_csv import read_contacts_csv
from ndo_pin.residual.detector import ContactDetector

REPO = Path(__file__).resolve().parents[1]
POSE = np.array([0.0, -0.6, 0.0, -2.2, 0.0, 1.7, 0.8])
FR3_POSE = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])


@pytest.fixture(scope="module")
def panda():
    from ndo_pin.contact import contact_surfaces

    model = ndo_pin.load_model("panda_arm")
    return model, contact_surfaces(model)


@pytest.fixture(scope="module")
def fr3():
    pytest.importorskip("franky_sim", reason="the FR3's meshes come with franky-sim")
    from ndo_pin.live.localizing import surfaces_for
    from ndo_pin.models.fr3 import fr3_urdf

    franky = ndo_pin.load_model(fr3_urdf().parent / "fr3_clean.urdf")  # what franky reports
    return franky, *surfaces_for(franky)


def test_frankys_urdf_gets_the_fr3s_surfaces(fr3):
    from ndo_pin.models.fr3 import same_kinematics

    franky, model, surfaces = fr3
    assert model is not franky and same_kinematics(model, franky)
    assert model.nv == franky.nv == 7
    assert "fr3_link5" in surfaces.links and "fr3_hand" in surfaces.links
    moved = franky.copy()
    moved.jointPlacements[4].translation += np.array([0.0, 0.0, 1e-3])  # a joint 1 mm off
    assert not same_kinematics(model, moved)


def test_surface_pushes_press_into_the_surface_inside_the_cone(fr3):
    _, model, surfaces = fr3
    pushes = surface_pushes(12, model, surfaces, FR3_POSE, start=1.0, spacing=0.6,
                            bodies=("link5", "link7", "hand"), seed=4)  # fmt: skip
    assert pushes == surface_pushes(12, model, surfaces, FR3_POSE, start=1.0, spacing=0.6,
                                    bodies=("link5", "link7", "hand"), seed=4)  # fmt: skip
    data = model.createData()
    pin.framesForwardKinematics(model, data, FR3_POSE)
    for push in pushes:
        link = next(i for i, name in enumerate(surfaces.links) if body_of(name) == push.body)
        frame = model.getFrameId(surfaces.links[link], pin.FrameType.BODY)
        # the point is one of the link's candidates (moved into the link's frame)
        mine = np.flatnonzero(surfaces.link == link)
        placed = np.array([model.frames[frame].placement.actInv(p) for p in surfaces.point[mine]])
        k = mine[int(np.argmin(np.linalg.norm(placed - push.point, axis=1)))]
        assert_allclose(model.frames[frame].placement.actInv(surfaces.point[k]), push.point,
                        atol=1e-12)  # fmt: skip
        joint = int(surfaces.joint[k])
        inward = -(data.oMi[joint].rotation @ surfaces.normal[k])
        force = np.asarray(push.force)
        angle = np.arccos(force @ inward / np.linalg.norm(force))
        assert angle <= np.arctan(0.5) + 1e-9 and 10.0 <= np.linalg.norm(force) <= 25.0
        world = world_point(model, surfaces, FR3_POSE, push)
        assert_allclose(world, data.oMi[joint].act(surfaces.point[k]), atol=1e-12)
    with pytest.raises(InvalidInputError, match=r"expected bodies with surface points \["):
        surface_pushes(1, model, surfaces, FR3_POSE, start=0.0, bodies=("link9",))


def test_surface_pushes_are_pushes_a_pusher_can_make(fr3):
    """Checked by exact ray casts on the FR3's collision meshes (tests/_reach.py), not the
    candidates' test the generator uses: the ray from each point against its force is free
    of the arm for 30 cm."""
    from _reach import posed_mesh, reachable

    from ndo_pin.contact.source import franky_sim_fr3, urdf_source

    _, model, surfaces = fr3
    mesh = posed_mesh(model, FR3_POSE, urdf_source(model, urdf=franky_sim_fr3()))
    pushes = surface_pushes(30, model, surfaces, FR3_POSE, start=1.0, spacing=0.6,
                            bodies=("link4", "link5", "link7", "hand"), seed=2)  # fmt: skip
    free = [reachable(mesh, world_point(model, surfaces, FR3_POSE, p), p.force) for p in pushes]
    assert sum(free) >= 29, free  # 30 of 30 measured


def test_a_push_keeps_its_point_through_json():
    push = Push("link5", (1.0, 2.0, 3.0), 2.0, 0.3, (0.01, -0.02, 0.05))
    assert push_from_dict(push_dict(push)) == push
    plain = Push("link5", (1.0, 2.0, 3.0), 2.0, 0.3)
    assert "point" not in push_dict(plain) and push_from_dict(push_dict(plain)) == plain
    message = r"expected finite values in Push.point, got \[0.0, nan, 0.0\]"
    with pytest.raises(InvalidInputError, match=message):
        Push("link5", (1.0, 2.0, 3.0), 2.0, 0.3, (0.0, np.nan, 0.0))


def _replay(model, log, **options):
    detector = ContactDetector(model.nv, quiet=1.0)
    estimator = LiveEstimator(ndo_pin.MomentumObserver(model, 45.0), capacity=len(log) + 1,
                              detector=detector, **options)  # fmt: skip
    for k in range(len(log)):
        estimator.step(float(log.t[k]), log.q[k], log.dq[k], log.tau[k])
    return estimator, estimator.finish()


def test_a_replayed_log_is_localized_as_offline(panda):
    model, surfaces = panda
    rng = np.random.default_rng(8)
    pushes = []
    for i, link in enumerate(("panda_link6", "panda_link7", "panda_hand")):
        candidates = np.flatnonzero(surfaces.link == surfaces.links.index(link))
        pushes.append(surface_push(model, surfaces, POSE, int(rng.choice(candidates)), 16.0,
                                   1.5 + i, 1.9 + i))  # fmt: skip
    log = held_log(model, POSE, pushes, duration=4.8, seed=6)
    ended = []
    estimator, result = _replay(model, log, localize=surfaces)
    estimator.detector.on_end = ended.append  # (after the run: nothing is called any more)
    assert len(result.contacts) == len(pushes)
    for c, push in zip(result.contacts, pushes, strict=True):
        assert c.link == push.link
        assert np.linalg.norm(c.point - push.point) < 0.02
        assert abs(np.linalg.norm(c.force) / np.linalg.norm(push.force) - 1.0) < 0.1
        track = c.localization.samples
        assert track.t[0] >= c.start and track.t[-1] <= c.end  # the event's samples only
    assert estimator.detector.sigma is not None and estimator.detector.sigma.shape == (7,)
    # the plain detector's events, unchanged
    _, plain = _replay(model, log)
    assert [(c.start, c.end) for c in plain.contacts] == [(c.start, c.end) for c in result.contacts]


def test_nothing_is_built_in_the_loop(panda, monkeypatch):
    """The tracker, its 3.3 mm candidates and the compiled fit are made before the first
    cycle: in the loop (the quiet window's end, an event's start) only σ changes. A build
    there took seconds on a fresh install, and franky drops the callbacks it cannot deliver
    meanwhile (a CI run lost 3,325 of 7,000)."""
    from ndo_pin.contact import ContactTracker, surfaces

    model, candidates = panda
    rng = np.random.default_rng(2)
    link = np.flatnonzero(candidates.link == candidates.links.index("panda_link6"))
    push = surface_push(model, candidates, POSE, int(rng.choice(link)), 16.0, 1.5, 1.9)
    log = held_log(model, POSE, [push], duration=2.5, seed=3)
    detector = ContactDetector(model.nv, quiet=1.0)
    estimator = LiveEstimator(ndo_pin.MomentumObserver(model, 45.0), capacity=len(log) + 1,
                              detector=detector, localize=candidates)  # fmt: skip

    def built(*args, **kwargs):
        raise AssertionError("built inside the loop")

    monkeypatch.setattr(ContactTracker, "__init__", built)
    monkeypatch.setattr(surfaces, "contact_surfaces", built)
    for k in range(len(log)):
        estimator.step(float(log.t[k]), log.q[k], log.dq[k], log.tau[k])
    (contact,) = estimator.detector.events
    assert contact.link == "panda_link6"
    assert estimator.detector.sigma is not None  # measured at the quiet window's end


def test_prepare_localizing_builds_what_the_estimator_needs(panda, monkeypatch):
    """After ``prepare_localizing`` a localizing estimator is made without building
    candidates or preparing them again: what lets ``live`` read the robot's clock first."""
    from ndo_pin.contact import fit, surfaces
    from ndo_pin.live.localizing import prepare_localizing

    model = panda[0]
    candidates = surfaces.contact_surfaces(model, spacing=0.012)  # none of the others' levels
    prepare_localizing(model, candidates)

    def built(*args, **kwargs):
        raise AssertionError("built when the estimator was made")

    monkeypatch.setattr(surfaces, "contact_surfaces", built)
    monkeypatch.setattr(fit.Prepared, "__init__", built)
    estimator = LiveEstimator(ndo_pin.MomentumObserver(model, 45.0), capacity=10,
                              detector=ContactDetector(model.nv, quiet=1.0),
                              localize=candidates)  # fmt: skip
    assert estimator.detector.sigma is None  # measured later, at the quiet window's end


def test_localize_needs_a_detector(panda):
    with pytest.raises(InvalidInputError, match="expected a detector with localize="):
        LiveEstimator(ndo_pin.MomentumObserver(panda[0], 45.0), capacity=10, localize=True)


_PUSHED = re.compile(r"franky-sim will push (\w+) with ([\d.]+) N at ([\d.]+) s for ([\d.]+) s,"
                     r" at \(([-\d.]+), ([-\d.]+), ([-\d.]+)\) m")  # fmt: skip


def test_live_sim_pushes_are_reported_on_their_links(tmp_path):
    pytest.importorskip("franky", reason="franky-control has wheels for Linux x86_64 only")
    pytest.importorskip("franky_sim", reason="franky-sim is not installed")
    out = tmp_path / "run"
    env = dict(os.environ, PYTHONPATH=str(REPO), PYTHONUNBUFFERED="1")
    command = [
        sys.executable,
        "-m",
        "ndo_pin",
        "live",
        "--sim",
        "--sim-pushes",
        "3",
        "--localize",
        "--duration",
        "7",
        "--seed",
        "6",
        "--no-page",
        "--out",
        str(out),
    ]
    done = subprocess.run(command, capture_output=True, text=True, env=env, timeout=300)
    assert done.returncode == 0, done.stderr
    pushes = [m.groups() for m in map(_PUSHED.search, done.stdout.splitlines()) if m]
    assert len(pushes) == 3, done.stdout
    rows = read_contacts_csv(out / "contacts.csv")
    said = f"{done.stdout}\n{done.stderr}"  # the run's own account, for a failure's message
    assert "stepped without this client's command" not in done.stderr, said
    assert "never reached the estimator" not in done.stderr, said
    right = 0
    for body, _, start, duration, x, y, z in pushes:
        start, end = float(start), float(start) + float(duration)
        found = [r for r in rows if start - 0.01 <= r.start <= end]
        assert len(found) == 1, (body, start, said)
        point = np.array([float(x), float(y), float(z)])
        error = np.linalg.norm(found[0].point - point)
        assert error < max(0.03, found[0].spread), (body, found[0], said)  # or within its spread
        assert f"on {found[0].link} at" in done.stdout
        right += body_of(found[0].link) == body
    assert "hold for 7 s: momentum observer K = 20" in done.stdout  # --localize's gain
    # measured with seed 6: all three on their links, the link-5 pushes 0.7 and 1.0 cm off,
    # the link-4 one 11 cm off along the link, inside its spread of 21 cm (seed 1 draws a
    # 10.4 N push on link 4 that moves the joints too little to be detected)
    assert right >= 2, rows


def test_the_bench_times_the_callback_with_the_tracker_in_it():
    """``bench --only live-localize`` on two pushes (about 8 s of real time): every cycle is
    timed, the cycles the tracker ran on are told apart from the others, and the pushes are
    found (no timing is asserted: speed claims come from ``python -m ndo_pin bench``)."""
    pytest.importorskip("franky", reason="franky-control has wheels for Linux x86_64 only")
    pytest.importorskip("franky_sim", reason="franky-sim is not installed")
    from ndo_pin.bench.live_localize import bench_live_localize, format_live_localize

    bench = bench_live_localize(pushes=2, seed=1)
    assert bench.duration == pytest.approx(2.0 + 2 * 1.2 + 1.0)
    assert bench.cycles >= 0.99 * bench.duration * 1000 and bench.lost == 0
    assert bench.pushed == 2 and bench.found >= 1
    assert 200 <= bench.inside_cycles <= 0.5 * bench.cycles  # events of about 0.6-0.8 s
    for p50, p99, top in (bench.inside, bench.outside):
        assert 0.0 < p50 <= p99 <= top
    assert bench.inside[0] > bench.outside[0]  # the tracker's work is in the callback
    table = format_live_localize(bench)
    assert table.count("\n") == 3 and "inside the events" in table and "0 lost" in table
