"""``python -m ndo_pin reproduce`` and ``ndo_pin.reproduction``: metrics, figures, writers."""

from __future__ import annotations

import json

import numpy as np
import pytest

import ndo_pin.comparison.study
import ndo_pin.reproduction.cases
import ndo_pin.reproduction.run
import ndo_pin.sim.sweep
from ndo_pin.__main__ import main
from ndo_pin.cli.reproduce import FORMATS
from ndo_pin.errors import InvalidInputError
from ndo_pin.reproduction import (
    FIGURE_FORMATS,
    FigureFormat,
    compared_observers,
    comparison_writer,
    reproduce,
    standard_writers,
)
from ndo_pin.reproduction.pages import write_case_pages

SIGNATURES = {"png": b"\x89PNG\r\n\x1a\n", "pdf": b"%PDF-", "svg": b"<?xml"}
KINDS = ("disturbance", "joint_angles", "control_input", "tip_trajectory", "tracking_error")


def test_cli_writes_metrics_figures_comparison_and_pages(tmp_path, capsys):
    out = tmp_path / "out"
    # 2 s runs (1 s after the transient) keep this test to a few seconds.
    assert main(["reproduce", "--out", str(out), "--duration", "2"]) == 0
    printed = capsys.readouterr().out
    assert "friction_payload" in printed and "improvement" in printed

    document = json.loads((out / "metrics.json").read_text())
    assert document["settings"]["duration_s"] == 2.0
    assert set(document["cases"]) == {"ripple", "friction_payload"}
    for case in document["cases"].values():
        assert len(case["without_ndo"]["tracking_rmse_rad"]) == 3
        assert len(case["with_ndo"]["tracking_rmse_rad"]) == 3
        assert len(case["with_ndo"]["estimation_rmse"]) == 3
        assert len(case["disturbance_rms"]) == 3
        assert np.all(np.isfinite(case["with_ndo"]["tracking_rmse_rad"]))
    sweep = document["payload_sweep"]
    masses = [row["payload_kg"] for row in sweep]
    assert len(sweep) >= 6 and masses[0] == 0.0 and masses[-1] >= 5.0
    for row in sweep:
        assert row["rmse_with_rad"] < row["rmse_without_rad"]

    names = [f"{case}_{kind}.png" for case in document["cases"] for kind in KINDS]
    for name in [*names, "payload_sweep.png", "observer_comparison.png"]:
        assert (out / name).read_bytes().startswith(SIGNATURES["png"]), name
    for case in document["cases"]:
        page = (out / f"{case}.html").read_text()
        # Self-contained: meshcat's viewer is inlined, nothing is fetched from a network.
        assert "MeshCat.Viewer" in page and 'src="http' not in page, case


def test_figures_in_the_chosen_format_from_the_runs_already_made(tmp_path, monkeypatch):
    fmt, calls = "svg", []

    def counted(simulate):
        def wrapper(*args, **kwargs):
            calls.append(args[0].name)
            return simulate(*args, **kwargs)

        return wrapper

    for module in (ndo_pin.reproduction.cases, ndo_pin.sim.sweep):
        monkeypatch.setattr(module, "simulate", counted(module.simulate))
    result = reproduce(
        tmp_path, duration=1.5, payloads=(0.0,), progress=False, style=FigureFormat(fmt, 50)
    )
    # Two cases and one payload, each without and with NDO: the figures ran nothing more.
    assert sorted(calls) == ["friction_payload"] * 4 + ["ripple"] * 2
    figures = [p for p in result.files if p.suffix == f".{fmt}"]
    assert len(figures) == 2 * len(KINDS) + 1
    assert all(p.read_bytes().startswith(SIGNATURES[fmt]) for p in figures)
    assert not list(tmp_path.glob("*.png"))


@pytest.mark.parametrize("fmt", FIGURE_FORMATS)
def test_figure_format_saves_that_file_type(tmp_path, fmt):
    from matplotlib.figure import Figure

    fig = Figure(figsize=(2, 2))
    fig.subplots().plot([0, 1], [1, 0])
    path = FigureFormat(fmt, 40).checked().save(fig, tmp_path, "x")
    assert path == tmp_path / f"x.{fmt}" and path.read_bytes().startswith(SIGNATURES[fmt])


QUICK = {"step_duration": 0.5, "cost_number": 20, "cost_repeat": 1, "sweep": False}


def test_the_comparison_figure_reuses_reproduces_runs(tmp_path, monkeypatch):
    """With the compared observers in reproduce's runs without NDO, the comparison's paper
    cases are not run again, and their numbers are those of its own runs of that length."""
    from ndo_pin.comparison import scenarios

    cases = reproduce(
        None, duration=1.6, payloads=(0.0,), progress=False, observers=compared_observers()
    ).cases
    own = ndo_pin.comparison.study.run_comparison(paper_duration=1.6, **QUICK)
    seen = {}
    real = ndo_pin.comparison.study.run_comparison

    def recorded(**kwargs):
        seen.update(kwargs)
        return real(**dict(kwargs, **QUICK))

    def not_again(*_args, **_kwargs):
        raise AssertionError("a paper case ran again")

    monkeypatch.setattr(ndo_pin.comparison.study, "run_comparison", recorded)
    monkeypatch.setattr(scenarios, "paper_case", not_again)
    (path,) = comparison_writer(FigureFormat("svg", 50))(cases, [], tmp_path)
    assert path == tmp_path / "observer_comparison.svg"
    assert set(seen["paper_runs"]) == {"ripple", "friction_payload"}
    reused = recorded(paper_runs=seen["paper_runs"])
    for case, rows in own.paper_rms.items():
        for label, rms in rows.items():
            np.testing.assert_allclose(reused.paper_rms[case][label], rms, rtol=1e-12, atol=0)


def test_without_the_observers_the_comparison_runs_as_long_as_reproduce(tmp_path, monkeypatch):
    seen = {}
    real = ndo_pin.comparison.study.run_comparison

    def recorded(**kwargs):
        seen.update(kwargs)
        return real(**dict(kwargs, **QUICK))

    monkeypatch.setattr(ndo_pin.comparison.study, "run_comparison", recorded)
    cases = reproduce(None, duration=1.6, payloads=(0.0,), progress=False).cases
    comparison_writer()(cases, [], tmp_path)
    assert seen["paper_duration"] == pytest.approx(1.6) and seen["paper_runs"] == {}


def test_standard_writers():
    assert len(standard_writers(viewer=False)) == 2  # observer comparison, gain frontier
    writers = standard_writers()
    assert len(writers) == 3 and writers[2] is write_case_pages
    assert FORMATS == FIGURE_FORMATS


def test_reproduce_returns_the_runs_and_calls_extra_writers(tmp_path):
    def writer(cases, sweep, out_dir):
        path = out_dir / "extra.txt"
        path.write_text(f"{sorted(cases)} {len(sweep)}")
        return [path]

    result = reproduce(
        tmp_path, duration=1.5, payloads=(0.0, 5.0), figures=False, progress=False, extras=[writer]
    )
    assert (tmp_path / "extra.txt").read_text() == "['friction_payload', 'ripple'] 2"
    assert result.files == (tmp_path / "metrics.json", tmp_path / "extra.txt")
    assert result.cases["ripple"].with_ndo.time[-1] == 1.5


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"duration": 1.0}, r"at least 1.5 s .* got 1.0"),
        ({"duration": float("nan")}, "got nan"),
        ({"duration": "2"}, "expected a duration in seconds, got '2'"),
        ({"payloads": (0.0, -1.0)}, r"payload masses >= 0, got \[0.0, -1.0\]"),
        ({"payloads": ()}, "one or more"),
        ({"style": FigureFormat("jpg", 100)}, "figure format in .* got 'jpg'"),
        ({"style": FigureFormat("png", 0)}, "dpi between 1 and 1200, got 0"),
        ({"out_dir": ""}, "expected output folder as a folder path, got ''"),
    ],
)
def test_reproduce_checks_everything_before_running(kwargs, message, monkeypatch):
    def started(*_args, **_kwargs):
        raise AssertionError("a case ran before the arguments were checked")

    monkeypatch.setattr(ndo_pin.reproduction.run, "run_case", started)
    with pytest.raises(InvalidInputError, match=message):
        reproduce(**{"out_dir": None, **kwargs})
