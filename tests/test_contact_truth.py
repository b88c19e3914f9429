"""Contact localization against a truth: franky-sim's FR3 in MuJoCo pushed at random points of
its collision meshes, the residual from an identified model (tests/_surface_pushes.py says
how). Three pushes per link at each of three poses (72 pushes, about 30 s with the
identification); the table is printed (``pytest -s``) and quoted in docs/contact.md.

Measured (seed 5; issue 23's goals in brackets): links 5–7 and the hand 89–100 % right link
[≥ 97 %], point error median 0.2–0.5 cm [≤ 1 cm, ≤ 5 mm on 6–hand], force magnitude
1.1–3.1 % [≤ 5 %], direction 0.9–2.5° [≤ 3°]; link 4 89 % [≥ 90 %], 6.3 cm [≤ 3 cm];
link 3 78 % [≥ 75 %]; links 3–hand p90 10.2 cm [≤ 5 cm]; the truth within 1 cm of the
consistent set 100 % [≥ 90 %]; links 1–2 never given a point. The thresholds below are those
numbers with a margin of one push in nine.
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
    assert s["right"] >= 0.88  # 89-100 % measured
    assert s["point"] <= (0.01 if link == "fr3_link5" else 0.005)  # 0.2-0.5 cm measured
    assert s["magnitude"] <= 0.05  # 1.1-3.1 % measured
    assert s["direction"] <= 3.0  # 0.9-2.5 deg measured


def test_pushes_on_links_3_and_4_are_named(scores):
    assert scores["fr3_link4"]["right"] >= 0.88  # 89 % measured (8 of 9)
    assert scores["fr3_link4"]["point"] <= 0.08  # 6.3 cm measured
    assert scores["fr3_link3"]["right"] >= 0.66  # 78 % measured (7 of 9)
    assert scores["3-hand"]["p90"] <= 0.12  # 10.2 cm measured
    assert scores["3-hand"]["in_set"] >= 0.9  # 100 % measured


def test_pushes_near_the_base_get_no_point(pushed):
    near = [s for s, _, _ in pushed if s.link in LINKS[:2] and s.found]
    assert near  # a few are detected at all (most move the joints too little)
    for s in near:
        assert s.named is None and np.isnan(s.point)  # named at most: consistent_links


def test_the_consistent_set_holds_the_truth(pushed):
    found = [s for s, _, _ in pushed if s.found and s.link not in LINKS[:2]]
    assert np.mean([s.in_set for s in found]) >= 0.95  # 100 % measured


def test_the_tracker_follows_the_pushes_sample_by_sample(pushed):
    """The live path: one ContactTracker per event, started at its first sample, updated
    on every later one: its summary names the link, its estimate at the sample of the
    strongest residual is near the truth (taken in the middle of the push's hold)."""
    from _surface_pushes import arm

    nominal, _, identified = arm()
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
    assert agree >= len(rows) - 2  # 11 of 12 measured
    assert np.median(errors) <= 0.01  # 3.7 mm measured
