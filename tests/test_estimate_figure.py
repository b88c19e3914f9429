"""estimate.png (issue 26 item 6): each detected contact's span shaded, the true contacts' spans
marked where they are known (a simulated log's f_ext, the pushes a live simulation was given)."""

from __future__ import annotations

import warnings
from types import SimpleNamespace

import numpy as np
import pytest
from matplotlib.colors import to_rgba
from matplotlib.patches import Rectangle

import ndo_pin
import ndo_pin.sim as sim
from ndo_pin.cli import main
from ndo_pin.errors import InvalidInputError
from ndo_pin.estimation.figure import estimate_figure, true_spans
from ndo_pin.logs import LogCleaningWarning, record

TOUCHES = ((1.5, 1.8), (2.2, 2.5))  # [s]


@pytest.fixture(scope="module")
def touched(arm3r):
    """A recorded arm3r run, held still and pushed at its tip twice (TOUCHES), its estimate."""
    zeros = ((0.0,),) * 3
    still = sim.MultiSineReference(offset=(0.3, -0.5, 0.8), amplitude=zeros,
                                   frequency=((1.0,),) * 3, phase=zeros)  # fmt: skip
    pushes = tuple(sim.ContactForce("tip", (0.0, 0.0, -20.0, 0.0, 0.0, 0.0), a, b)
                   for a, b in TOUCHES)  # fmt: skip
    scenario = sim.Scenario(name="pushed", robot="arm3r", reference=still, contacts=pushes,
                            duration=3.0)  # fmt: skip
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", LogCleaningWarning)
        log = record(sim.simulate(scenario), arm3r, rate=500.0, velocity_noise=1e-3,
                     current_noise=0.02, seed=4)  # fmt: skip
    return log, ndo_pin.estimate(ndo_pin.MomentumObserver(arm3r), log)


def _spans(ax, color: str) -> list[tuple[float, float]]:
    """(x0, x1) of the axes' spans (axvspan's Rectangles since matplotlib 3.9) of a color."""
    return [
        (p.get_x(), p.get_x() + p.get_width())
        for p in ax.patches
        if isinstance(p, Rectangle) and to_rgba(p.get_facecolor())[:3] == to_rgba(color)[:3]
    ]


def test_the_true_spans_are_where_f_ext_is_not_zero(touched):
    log, _ = touched
    found = true_spans(log)
    assert len(found) == 2
    step = float(np.median(np.diff(log.t)))
    for (a, b), (x0, x1) in zip(TOUCHES, found, strict=True):
        assert abs(x0 - a) <= 2 * step and abs(x1 - b) <= 2 * step


def test_detected_contacts_are_shaded_and_the_truth_marked_on_every_panel(touched):
    log, estimate = touched
    events = ndo_pin.detect_contacts(estimate)
    assert len(events) == 2
    fig = estimate_figure(estimate, log, contacts=events)
    for ax in fig.axes:
        shaded = _spans(ax, "tab:red")
        assert shaded == [(e.start, e.end) for e in events]
        assert _spans(ax, "tab:green") == true_spans(log)
    labels = fig.axes[0].get_legend().get_texts()
    assert [t.get_text() for t in labels][-2:] == ["detected contact", "true contact"]
    # given spans replace the log's (live --sim: the pushes it scheduled), none drawn if empty
    fig = estimate_figure(estimate, log, truth=[(1.0, 1.1)])
    assert _spans(fig.axes[0], "tab:green") == [(1.0, 1.1)] and not _spans(fig.axes[0], "tab:red")
    bare = SimpleNamespace(**{**vars(log), "f_ext": None})
    assert true_spans(bare) == [] and true_spans(None) == []


def test_bad_spans_are_named(touched):
    log, estimate = touched
    with pytest.raises(InvalidInputError, match=r"expected contacts as events with start and end"):
        estimate_figure(estimate, log, contacts=[3.0])
    with pytest.raises(InvalidInputError, match=r"expected truth as \(start, end\) pairs \[s\]"):
        estimate_figure(estimate, log, truth=[1.0, 2.0])


def test_the_cli_draws_the_contacts_into_estimate_png(touched, tmp_path, capsys):
    log, _ = touched
    log.write_csv(tmp_path / "touched.csv")
    out = tmp_path / "out"
    args = ["estimate", str(tmp_path / "touched.csv"), "--robot", "arm3r", "--no-page"]
    assert main([*args, "--contacts", "--out", str(out)]) == 0
    assert "2 contact event(s)" in capsys.readouterr().out
    png = (out / "estimate.png").read_bytes()
    assert main([*args, "--out", str(tmp_path / "plain")]) == 0
    assert png != (tmp_path / "plain" / "estimate.png").read_bytes()  # the shading


def test_a_joint_that_sees_nothing_is_not_drawn_at_its_rounding_noise(touched):
    log, estimate = touched
    fig = estimate_figure(estimate, log)
    low, high = fig.axes[0].get_ylim()  # joint 1's axis is vertical: the push has no torque
    assert high - low >= 0.02 * np.abs(estimate.f_hat).max()
