"""Contact localization against a truth: franky-sim's FR3 in MuJoCo pushed at random points of
its collision meshes, the residual from an identified model (tests/_surface_pushes.py says
how). Three pushes per link at each of three poses (72 pushes, about 30 s with the
identification); the table is printed (``pytest -s``) and quoted in docs/contact.md.

Every push is one a pusher can make: the ray from its point against its force meets no
collision mesh within 30 cm (``reachable``, exact ray casts). Measured (seed 5, momentum
observer K = 20; issue 23's goals in brackets): links 5–7 and the hand 36 of 36 right link
[≥ 97 %], point error median 0.1–0.6 cm [≤ 1 cm, ≤ 5 mm on 6–hand], force magnitude
2.2–3.0 % [≤ 5 %], direction 0.2–0.5° [≤ 3°]; link 4 9 of 9 [≥ 90 %], 1.2 cm [≤ 3 cm];
link 3 8 of 9 [≥ 75 %]; links 3–hand p90 5.4 cm [≤ 5 cm]; the truth within 1 cm of the
consistent set 100 % [≥ 90 %]; of the 11 pushes on links 1–2 detected, none given a point.
The thresholds below are those numbers with a margin of about one push in nine.
docs/contact.md has three such runs with eight pushes per link (seeds 5–7, 576 pushes),
at K = 20 and at the library's K = 45.
"""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("mujoco")
pytest.importorskip("franky_sim")

from _surface_pushes import LINKS, format_table, run, table

from ndo_pin.contact import ContactTracker, contact_surfaces


@pytest.fixture(scope="module")
def pushed():
    return run(per_link=3)


@pytest.fixture(scope="module")
def scores(pushed):
    scores = table([row[0] for row in pushed])
    print("\n" + format_table(scores))
    return scores


@pytest.mark.parametrize("link", LINKS[4:])
def test_pushes_on_links_5_to_the_hand_are_found_to_millimetres(scores, link):
    s = scores[link]
    assert s["found"] == 1.0
    assert s["right"] >= 0.88  # 9 of 9 measured on each
    assert s["point"] <= (0.012 if link == "fr3_link5" else 0.005)  # 0.1-0.6 cm measured
    assert s["magnitude"] <= 0.05  # 2.2-3.0 % measured (issue 23's goal)
    assert s["direction"] <= 3.0  # 0.2-0.5 deg measured


def test_pushes_on_links_3_and_4_are_named(scores):
    assert scores["fr3_link4"]["right"] >= 0.88  # 9 of 9 measured
    assert scores["fr3_link4"]["point"] <= 0.03  # 1.2 cm measured
    assert scores["fr3_link3"]["right"] >= 0.77  # 8 of 9 measured (to link 2: no point)
    assert scores["3-hand"]["p90"] <= 0.07  # 5.4 cm measured
    assert scores["3-hand"]["in_set"] >= 0.9  # 100 % measured


def test_pushes_near_the_base_get_no_point(pushed):
    """Links 1-2: no point, named at most in ``consistent_links``; the exception is the
    next observable link (docs/contact.md: 2 of 73 in three runs of eight pushes per link)."""
    near = [s for s, _, _ in pushed if s.link in LINKS[:2] and s.found]
    assert len(near) >= 6  # 11 of 18 detected (most others move the joints too little)
    pointed = [s for s in near if s.named is not None]
    assert len(pointed) <= 1 and all(s.named == "fr3_link3" for s in pointed)  # 0 measured
    for s in near:
        if s.named is None:
            assert np.isnan(s.point)


def test_the_consistent_set_holds_the_truth(pushed):
    found = [s for s, _, _ in pushed if s.found and s.link not in LINKS[:2]]
    assert np.mean([s.in_set for s in found]) >= 0.95  # 100 % measured


def test_the_tracker_follows_the_pushes_sample_by_sample(pushed):
    """The live path: one ContactTracker per event, started at its first sample, updated
    on every later one: its summary names the link, its estimate at the sample of the
    strongest residual is near the truth (taken in the middle of the push's hold)."""
    from _surface_pushes import arm

    nominal, _, identified, _ = arm()
    surfaces = contact_surfaces(nominal)
    agree, errors = 0, []
    rows = [row for row in pushed if row[1] is not None and row[0].link in LINKS[4:]][::3]
    assert len(rows) >= 8
    for scored, _, (t, q, residual, sigma, point) in rows:
        tracker = ContactTracker(identified, surfaces=surfaces, sigma=sigma)
        found = [tracker.start(q[0], residual[0], t[0])]
        found += [tracker.update(q[i], residual[i], t[i]) for i in range(1, len(t))]
        summary = tracker.summary()
        agree += summary.link == scored.link
        errors.append(np.linalg.norm(found[summary.peak_index].point - point))
        assert len(summary.samples.t) == len(t)
    print(f"tracker: {agree} of {len(rows)} right, point error median {np.median(errors):.4f} m")
    assert agree >= len(rows) - 2  # 12 of 12 measured
    assert np.median(errors) <= 0.01  # 2.4 mm measured


def test_two_pushes_at_once_are_one_bad_fit(pushed):
    """Two simultaneous pushes (six pairs of links) are not one point contact: the misfit
    says so, far above the single pushes', and the estimate is near one of them at best."""
    from _surface_pushes import two_at_once

    single = [e.misfit for s, e, _ in pushed if e is not None and s.link not in LINKS[:2]]
    pairs = two_at_once()
    misfit = [e.misfit for e, _ in pairs]
    nearer = [np.min(np.linalg.norm(points - e.point, axis=1)) for e, points in pairs if e.link]
    held = [min(np.min(np.linalg.norm(e.consistent - p, axis=1)) for p in points) <= 0.01
            for e, points in pairs]  # fmt: skip
    print(
        f"\ntwo at once: misfit {np.round(misfit, 1)} (single pushes: median"
        f" {np.median(single):.1f}, p90 {np.percentile(single, 90):.1f}, max {np.max(single):.1f});"
        " the nearer push"
        f" {np.round(nearer, 3)} m from the estimate; one of them in the set {sum(held)}/6"
    )
    assert np.median(misfit) > 2.0 * np.percentile(single, 90)  # 60 against 2.6 measured
    assert sum(held) >= 2  # 3 of 6 measured (the more distal push, mostly)


def test_the_residual_comes_from_an_identified_model():
    """The plant is not the URDF; the identified model is close to the plant."""
    from _surface_pushes import arm

    report = arm()[3]
    nominal, identified = np.array(report.rms_fit_nominal), np.array(report.rms_fit)
    print(f"\nRMS torque error [N·m] nominal {nominal.round(3)}, identified {identified.round(3)}")
    assert nominal.max() > 0.2  # 0.27 measured (joint 2)
    assert identified.max() < 0.03  # 0.010 measured


def test_the_panda_of_example_robot_data_too():
    """The same on example-robot-data's Panda (its URDF in MuJoCo, ``urdf_mujoco``; masses
    and centres of mass perturbed as the FR3's, the model identified on the plant): two
    pushes per link on links 4 to the hand at the first two poses (20 pushes). Measured:
    links 5-hand 16 of 16 right, point median 0.1-0.3 cm, force 1.6-2.7 %; link 4 4 of 4,
    4.0 cm; the truth within 1 cm of the consistent set 20 of 20."""
    from _surface_pushes import PANDA_LINKS, POSES

    rows = run(per_link=2, seed=9, poses=POSES[:2], robot="panda", links=PANDA_LINKS[3:])
    scores = table([row[0] for row in rows], links=PANDA_LINKS[3:])
    print("\n" + format_table(scores))
    distal = [row[0] for row in rows if row[0].link in PANDA_LINKS[4:]]
    print(f"links 5-hand: point median {np.nanmedian([s.point for s in distal]):.4f} m")
    assert np.mean([s.named == s.link for s in distal]) >= 0.8  # 16 of 16 measured
    assert np.nanmedian([s.point for s in distal]) <= 0.01  # 1.5 mm measured (all 16)
    assert np.nanmedian([s.magnitude for s in distal]) <= 0.05
    assert scores["3-hand"]["in_set"] >= 0.9
