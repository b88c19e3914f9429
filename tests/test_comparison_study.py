"""The comparison study on a short run: the claims notebook 03 makes, and its figure."""

from __future__ import annotations

import itertools
import math
import warnings

import numpy as np
import pytest

from ndo_pin.comparison import metrics, scenarios
from ndo_pin.comparison.arms import arm3r
from ndo_pin.comparison.figure import save_comparison_figure
from ndo_pin.comparison.findings import findings, recommendation
from ndo_pin.comparison.study import (
    NDO_GAIN,
    NDO_MATCHED_GAIN,
    STEP_WRENCHES,
    VELOCITY_NOISE,
    observers_for,
    run_comparison,
    table,
)
from ndo_pin.errors import InvalidInputError

SHORT = {"paper_duration": 3.0, "step_duration": 0.8, "cost_number": 200, "cost_repeat": 3}
ARMS = ("arm3r", "panda (7 DOF)")


@pytest.fixture(scope="module")
def result():
    return run_comparison(**SHORT)


@pytest.fixture(scope="module")
def found(result):
    return findings(result)


def test_ndo_passes_more_velocity_noise_than_dob_q2_and_momentum_at_equal_settling(found):
    for arm in ARMS:
        # Measured: 20× and 16× (DOB Q²), 1.9× and 2.7× (momentum), on arm3r and the Panda.
        assert found.noise_vs_dob2[arm] > 8.0, arm
        assert found.noise_vs_momentum[arm] > 1.3, arm


def test_ndo_noise_is_the_velocity_noise_times_c_x(result):
    # f̂ = ψ + c·X·q̇: joint i sees c·σ·√i of white velocity noise straight through.
    expected = NDO_GAIN["arm3r"] * VELOCITY_NOISE * math.sqrt(3.0)
    np.testing.assert_allclose(result.noise["arm3r"]["NDO c·X"], expected, rtol=0.1)


def test_momentum_and_dob_q1_coincide(result, found):
    assert found.momentum_dob1_gap < 0.02  # measured 0.5 %
    for arm in ARMS:
        np.testing.assert_allclose(
            result.settling[arm]["momentum K=45"], result.settling[arm]["DOB Q¹ ω=45"], atol=2e-3
        )


def test_decoupled_dob_is_far_worse_on_the_paper_cases(found):
    assert min(found.decoupled_vs_ndo.values()) > 10.0  # measured 35× and 82× (10 s runs)


def test_speed_matched_ndo_tracks_the_paper_cases_better_than_momentum(found):
    assert max(found.matched_vs_momentum.values()) < 0.8  # measured 0.47 and 0.57
    assert min(found.ndo_vs_momentum.values()) > 1.5  # at c = 50 it is slower: 2.4 and 2.7


def test_matched_gain_matches_the_momentum_observers_step_settling():
    arm = arm3r()
    chosen = observers_for(arm.name, matched=True)
    chosen = {k: chosen[k] for k in ("momentum K=45", f"NDO c={NDO_MATCHED_GAIN:g}")}
    run = scenarios.step_wrench(arm, np.array(STEP_WRENCHES[arm.name]), chosen, 0.1, 0.5)
    times = [metrics.settling_time(run, label) for label in chosen]
    np.testing.assert_allclose(times[1], times[0], rtol=0.1)  # measured 0.065 and 0.066 s


def test_settling_depends_on_the_arm_for_the_ndo_not_for_momentum(found):
    momentum = list(found.momentum_settling.values())
    np.testing.assert_allclose(momentum[0], momentum[1], rtol=0.1)  # K sets it everywhere
    assert all(t > 0.1 for t in found.ndo_settling.values())  # slower than K = 45 on both


def test_costs_are_per_update_and_above_one_aba(result, found):
    for arm in ARMS:
        assert set(result.cost[arm]) == set(observers_for(arm))
        # per update, not per run: µs, not ms (1 ms leaves room for a loaded machine)
        assert all(result.aba_cost[arm] < c < 1000.0 for c in result.cost[arm].values())
    assert found.slowest_update < 1000.0


def test_table_and_recommendation_quote_the_numbers(result, found):
    text = table(result)
    for label in observers_for("arm3r", decoupled=True, matched=True):
        assert label in text
    advice = recommendation(found)
    assert f"{min(found.decoupled_vs_ndo.values()):.1f}" in advice
    assert "lower than the momentum observer's" in advice  # the speed-matched NDO
    assert advice.count("\n- ") == 5


def test_sweep_noise_grows_with_gain(result):
    for arm in ARMS:
        for family, rows in result.sweep[arm].items():
            noise = [row[2] for row in rows]
            assert all(a < b for a, b in itertools.pairwise(noise)), family


def test_run_comparison_checks_durations():
    with pytest.raises(InvalidInputError, match=r"expected paper_duration > 1 s and step_du"):
        run_comparison(paper_duration=0.5)


def test_figure_is_written(result, tmp_path):
    path = save_comparison_figure(tmp_path / "out", result)
    assert path == tmp_path / "out" / "observer_comparison.png"
    assert path.read_bytes().startswith(b"\x89PNG")


def test_figure_content(result):
    """Panel (a) draws the errors themselves from the step on (no floor that reads as data);
    panel (d)'s value labels stay clear of its legend."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    from ndo_pin.comparison.figure import comparison_figure

    fig = comparison_figure(result)
    renderer = FigureCanvasAgg(fig).get_renderer()
    fig.draw(renderer)
    step, _, paper, cost = fig.axes
    run = result.step_runs["panda (7 DOF)"]
    after = run.time >= run.event
    lines = step.get_lines()
    assert [line.get_label() for line in lines] == list(run.estimates)
    for line in lines:
        np.testing.assert_array_equal(line.get_xdata(), run.time[after])
        error = np.linalg.norm(run.error(line.get_label()), axis=1)[after]
        np.testing.assert_array_equal(line.get_ydata(), error)
    legend = cost.get_legend().get_window_extent(renderer)
    labels = [t for t in cost.texts if t.get_text()]
    assert len(labels) == sum(len(v) for v in result.cost.values())
    for text in labels:
        box = text.get_window_extent(renderer)
        assert box.y1 < legend.y0 or box.x1 < legend.x0 or box.x0 > legend.x1, text.get_text()
    assert paper.get_yscale() == "log" and len(paper.containers) == len(result.paper_rms["ripple"])


def test_figure_without_sweep_draws_cleanly(tmp_path):
    quick = run_comparison(1.5, 0.5, cost_number=50, cost_repeat=1, sweep=False)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # e.g. "No artists with labels found to put in legend"
        path = save_comparison_figure(tmp_path, quick)
    assert path.stat().st_size > 20_000
    assert math.isnan(findings(quick).noise_vs_dob2["arm3r"])  # needs the sweep


def test_closed_loop_tracking_tests_the_papers_claim():
    """With each observer compensating (3 s runs; the 10 s numbers are notebook 03's)."""
    from ndo_pin.comparison.findings import tracking_claim
    from ndo_pin.comparison.tracking import NONE, closed_loop_tracking

    tracking = closed_loop_tracking(3.0)
    assert set(tracking.rmse) == {"ripple", "friction_payload"}
    assert list(tracking.rmse["ripple"])[:2] == [NONE, "NDO c·X"]
    # The decoupled DOB in the computed-torque loop is worse than no compensation
    # (measured 3.9× and 1.1× at 3 s, 2.6× and 1.06× at 10 s) and far worse than the NDO.
    assert min(tracking.ratio("DOB decoupled", NONE).values()) > 1.02
    assert min(tracking.ratio("DOB decoupled", "NDO c·X").values()) > 10.0
    # The rigid-body DOB Q¹ tracks better than the NDO at c = 50 (2.4×, 1.8× at 3 s).
    assert min(tracking.ratio("NDO c·X", "DOB Q¹ ω=45").values()) > 1.2
    claim = tracking_claim(tracking)
    assert "worse" not in claim and "that of no compensation at all" in claim
    assert f"{min(tracking.ratio('DOB decoupled', 'NDO c·X').values()):.1f}" in claim
    with pytest.raises(InvalidInputError, match="expected cases among"):
        closed_loop_tracking(3.0, cases=("nope",))
    with pytest.raises(InvalidInputError, match="beyond the 1 s transient"):
        closed_loop_tracking(1.0)
