"""The gain comparison: designed Y against c·X and the momentum observer, measured."""

from __future__ import annotations

import numpy as np
import pytest
from _figure_checks import texts_outside

from ndo_pin.comparison import arms, frontier
from ndo_pin.comparison.frontier import frontier_figure, gain_comparison, gain_frontier


@pytest.fixture(scope="module")
def arm():
    return arms.arm3r()


@pytest.fixture(scope="module")
def rows(arm):
    return {row.label.split(",")[0].split(" ")[0]: row for row in gain_comparison(arm)}


def test_designed_gain_is_faster_at_the_paper_noise(rows):
    paper, designed = rows["paper"], rows["designed"]
    np.testing.assert_allclose(designed.feedthrough, paper.feedthrough, rtol=1e-5)
    assert designed.decay_rate > 3.0 * paper.decay_rate  # measured 14.7 vs 4.28 1/s
    assert designed.settling < 0.6 * paper.settling  # measured 0.167 vs 0.313 s
    # Equal ‖Y‖_F, equal measured velocity noise in f̂ (measured 0.85 vs 0.82 N·m).
    np.testing.assert_allclose(designed.noise, paper.noise, rtol=0.1)


def test_paper_shape_at_the_designed_rate_costs_noise(rows):
    matched = next(r for k, r in rows.items() if k.endswith("·X") and k != "paper")
    assert matched.decay_rate >= rows["designed"].decay_rate * 0.99
    assert matched.noise > 2.5 * rows["designed"].noise  # measured 2.61 vs 0.85 N·m (c = 170)


def test_momentum_at_the_same_settling_has_the_designed_noise(rows):
    momentum, designed = rows["momentum"], rows["designed"]
    np.testing.assert_allclose(momentum.settling, designed.settling, rtol=0.1)
    np.testing.assert_allclose(momentum.noise, designed.noise, rtol=0.1)  # 0.82 vs 0.85 N·m


def test_frontier_is_linear_in_the_budget_and_drawn(arm, rows, tmp_path):
    points = gain_frontier(arm, scales=(1.0, 2.0), redesign=False)
    symmetric = [p.decay_rate for p in points if p.shape == "symmetric"]
    paper = [p.decay_rate for p in points if p.shape == "paper"]
    np.testing.assert_allclose(symmetric[1] / symmetric[0], 2.0, rtol=0.05)  # Ṁ is small
    assert paper[0] == pytest.approx(rows["paper"].decay_rate, rel=1e-9)
    fig = frontier_figure({arm.name: points}, {arm.name: list(rows.values())})
    fig.savefig(tmp_path / "frontier.png", dpi=40)
    assert (tmp_path / "frontier.png").stat().st_size > 5000
    # Two panels side by side, as reproduce draws them: labels near an edge run inwards, so
    # every label stays inside its own panel and none is cut at the figure's edge.
    pair = frontier_figure({"a": points, "b": points}, {k: list(rows.values()) for k in "ab"})
    assert texts_outside(pair) == []
    renderer = pair.canvas.get_renderer()
    for ax in pair.axes:
        panel = ax.get_window_extent(renderer)
        for label in ax.texts:
            box = label.get_window_extent(renderer)
            assert panel.x0 <= box.x0 and box.x1 <= panel.x1, label.get_text()
        # σ of f̂ in mathtext: the font draws the combining hat of "f̂" as a bare f
        assert all(r"$\sigma(\hat f)$" in label.get_text() for label in ax.texts)
        boxes = [label.get_window_extent(renderer) for label in ax.texts]
        for i, a in enumerate(boxes):  # and no label is written over another
            for b in boxes[i + 1 :]:
                assert not (a.x0 < b.x1 and b.x0 < a.x1 and a.y0 < b.y1 and b.y0 < a.y1)


def test_frontier_reuses_the_comparisons_design(arm, rows, monkeypatch):
    # reproduce and notebook 06 run both at ‖50·X‖_F: the design is solved once, not twice.
    def no_second_solve(*args, **kwargs):
        raise AssertionError("design_gain solved again for a budget already designed")

    monkeypatch.setattr(frontier, "design_gain", no_second_solve)
    (point,) = gain_frontier(arm, scales=(1.0,), shapes=("symmetric",))
    assert point.decay_rate == rows["designed"].decay_rate
    np.testing.assert_allclose(point.noise, rows["designed"].feedthrough, rtol=1e-5)
