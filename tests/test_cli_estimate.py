"""``python -m ndo_pin estimate``: a log in, the estimate's files out; bad input exits 2."""

from __future__ import annotations

import json

import numpy as np
import pytest

import ndo_pin.sim as sim
from ndo_pin.cli import main
from ndo_pin.logs import JointLog, record


@pytest.fixture(scope="module")
def log_csv(tmp_path_factory, arm3r):
    folder = tmp_path_factory.mktemp("logs")
    log = record(sim.simulate(sim.FRICTION_PAYLOAD, duration=0.5), arm3r, rate=500.0)
    log.write_csv(folder / "arm.csv")
    return folder / "arm.csv", log


def test_estimate_writes_the_results_and_prints_a_summary(log_csv, tmp_path, capsys):
    path, log = log_csv
    friction = tmp_path / "friction.json"
    friction.write_text(json.dumps(sim.FRICTION_PAYLOAD.friction.to_dict()))
    out = tmp_path / "out"
    status = main(
        ["estimate", str(path), "--robot", "arm3r", "--friction", str(friction), "--out", str(out)]
    )
    printed = capsys.readouterr().out
    assert status == 0
    assert f"{len(log)} samples of 3 joints" in printed
    assert "momentum observer, K = 45, with the given friction" in printed
    assert sorted(p.name for p in out.iterdir()) == [
        "estimate.csv",
        "estimate.parquet",
        "estimate.png",
        "replay.html",
    ]
    rows = np.loadtxt(out / "estimate.csv", delimiter=",", skiprows=2)
    assert rows.shape == (len(log), 4)


def test_missing_velocities_are_made_from_positions(log_csv, tmp_path, capsys):
    _, log = log_csv
    JointLog.from_arrays(log.t, log.q, log.tau, None, log.joint_names).write_parquet(
        tmp_path / "no_dq.parquet"
    )
    args = ["estimate", str(tmp_path / "no_dq.parquet"), "--robot", "arm3r", "--no-page"]
    assert main([*args, "--observer", "ndo", "--out", str(tmp_path / "o")]) == 0
    assert "made from the positions" in capsys.readouterr().out


BAD = {
    "missing file": (lambda d, log: d / "none.csv", [], "none.csv: no such log file"),
    "unknown joints": (
        lambda d, log: _csv(d, JointLog.from_arrays(log.t, log.q, log.tau, log.dq)),
        [],
        r"missing \['joint1', 'joint2', 'joint3'\], extra \['joint_1'",
    ),
    "one sample": (lambda d, log: _csv(d, log.rows(0, 1)), [], "at least two samples, got 1"),
    "NaN row with --no-clean": (
        lambda d, log: _nan_csv(d, log),
        ["--no-clean"],
        r"log.csv: line 7: .*clean=True \(--clean\) drops it",
    ),
    "bad friction": (
        lambda d, log: _csv(d, log),
        ["--friction", "FRICTION"],
        "describes 2 joints, the robot has 3",
    ),
}


def _csv(folder, log):
    log.write_csv(folder / "log.csv")
    return folder / "log.csv"


def _nan_csv(folder, log):
    path = _csv(folder, log)
    lines = path.read_text().splitlines()
    lines[0] = lines[0].split(" sha256=")[0]  # a driver's file, not ndo_pin's (no digest)
    lines[6] = ",".join(["nan" if i == 2 else v for i, v in enumerate(lines[6].split(","))])
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.mark.parametrize("case", list(BAD))
def test_bad_input_is_one_line_exit_2_and_nothing_written(case, log_csv, tmp_path, capsys):
    make, extra, message = BAD[case]
    path = make(tmp_path, log_csv[1])
    friction = tmp_path / "f.json"
    friction.write_text(json.dumps({"coulomb": [1.0, 1.0], "viscous": [0.0, 0.0]}))
    extra = [str(friction) if a == "FRICTION" else a for a in extra]
    out = tmp_path / "out"
    status = main(["estimate", str(path), "--robot", "arm3r", "--out", str(out), *extra])
    error = capsys.readouterr().err
    assert status == 2
    assert len(error.strip().splitlines()) == 1 and "Traceback" not in error
    assert __import__("re").search(message, error), error
    assert not out.exists()


def test_nan_rows_are_dropped_by_default_as_read_log_does(log_csv, tmp_path, capsys):
    path = _nan_csv(tmp_path, log_csv[1])
    args = ["estimate", str(path), "--robot", "arm3r", "--no-page"]
    assert main([*args, "--out", str(tmp_path / "o")]) == 0
    assert "dropped 1 of" in capsys.readouterr().out
