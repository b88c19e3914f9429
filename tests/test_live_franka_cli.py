"""``python -m ndo_pin live``: bad arguments, an excitation that ``identify`` takes as it is,
a run stopped with Ctrl-C halfway (everything recorded is written), and franky-sim dying
with a killed command.

The runs start their own franky-sim (``--sim``, as on a fresh machine) and WAIT ON REAL
TIME (or slower: franky-sim is in lockstep with the client): each about 5 s of start-up
and a few seconds of motion.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest
from _procs import gone as _gone

from ndo_pin.cli import main
from ndo_pin.logs import read_log
from ndo_pin.residual.contacts_csv import COLUMNS

REPO = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["live", "--out", "x"], "one of the arguments --franka --sim is required"),
        (["live", "--sim", "--franka", "h", "--out", "x"], "not allowed with argument"),
        (["live", "--franka", "h", "--sim-pushes", "2", "--out", "x"], "need --sim"),
        (
            ["live", "--sim", "--quiet", "5", "--duration", "3", "--out", "x"],
            "--quiet: expected less than --duration 3 s, got 5",
        ),
        (["live", "--sim", "--duration", "0", "--out", "x"], "--duration: expected a finite"),
        (["live", "--sim", "--identified", "none.json", "--out", "x"], "no such file none.json"),
    ],
)
def test_bad_arguments_are_one_line_and_exit_2(argv, message, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as stop:
        sys.exit(main(argv))
    err = capsys.readouterr().err
    assert stop.value.code == 2 and message in err and err.count("\n") == 1
    assert not (tmp_path / "x").exists()


def _live(out: Path, *extra: str) -> subprocess.Popen:
    pytest.importorskip("franky", reason="franky-control has wheels for Linux x86_64 only")
    pytest.importorskip("franky_sim", reason="franky-sim is not installed")
    env = dict(os.environ, PYTHONPATH=str(REPO), PYTHONUNBUFFERED="1")
    command = [sys.executable, "-m", "ndo_pin", "live", "--sim", "--out", str(out), *extra]
    return subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=env)  # fmt: skip


def _wait_for(process: subprocess.Popen, prefix: str, timeout: float = 120.0) -> list[str]:
    lines, deadline = [], time.monotonic() + timeout
    while time.monotonic() < deadline:
        line = process.stdout.readline()
        if not line:
            break
        lines.append(line)
        if line.startswith(prefix):
            return lines
    process.kill()
    pytest.fail(f"no line starting with {prefix!r}: {lines}, {process.stderr.read()}")


def _server_pid(lines: list[str]) -> int:
    line = next(x for x in lines if x.startswith("franky-sim listening on"))
    return int(line.rsplit("process ", 1)[1].rstrip(")\n"))


def test_an_excitation_run_is_what_identify_takes(tmp_path, capsys):
    """3 s of excitation (two seeded waypoints), then ``identify`` on its log and URDF."""
    out = tmp_path / "excite"
    out.mkdir()
    for name in ("replay.html", "notes.txt"):  # a previous run's page, and the user's file
        (out / name).write_text("before", encoding="utf-8")
    process = _live(out, "--motion", "excite", "--duration", "3", "--no-page")
    try:
        printed, err = process.communicate(timeout=180)
    finally:
        process.kill()
    assert process.returncode == 0, err
    assert "excite: momentum observer K = 45" in printed and ", 0 contacts" in printed
    log = read_log(out / "log.parquet")
    # stopped at 3 s, then franky's stop motion brakes the moving arm (0.28 s measured)
    assert 2.99 < log.duration < 3.5 and np.max(np.diff(log.t)) <= 0.0011
    assert np.ptp(log.q, axis=0).max() > 0.1  # it moved
    # --out holds this run's files only: the old page is gone, the user's file stays
    assert not (out / "replay.html").exists() and (out / "notes.txt").read_text() == "before"
    capsys.readouterr()
    code = main(["identify", str(out / "log.parquet"), "--robot", str(out / "robot.urdf"),
                 "--out", str(tmp_path / "fr3.json")])  # fmt: skip
    assert code == 0, capsys.readouterr().err
    assert (tmp_path / "fr3.json").stat().st_size > 0


def test_ctrl_c_halfway_writes_everything_recorded(tmp_path):
    out = tmp_path / "run"
    process = _live(out, "--duration", "60", "--sim-pushes", "3", "--quiet", "0.5")
    try:
        lines = _wait_for(process, "hold for 60 s")
        server = _server_pid(lines)
        time.sleep(4.0)  # real time: a few seconds of holding, then Ctrl-C
        process.send_signal(signal.SIGINT)
        rest, err = process.communicate(timeout=120)
    finally:
        process.kill()
    assert process.returncode == 130, err
    done = next(line for line in rest.splitlines() if line.startswith("interrupted: "))
    samples = int(done.split()[1])
    log = read_log(out / "log.parquet")
    assert len(log) == samples > 500  # every sample the estimator saw
    assert np.max(np.diff(log.t)) <= 0.0011 and log.duration < 30.0  # stopped halfway
    table = pq.read_table(out / "estimate.parquet")
    assert table.num_rows == samples and table.column_names[0] == "t"
    header = (out / "contacts.csv").read_text(encoding="utf-8").splitlines()[0]
    assert header == ",".join(COLUMNS)  # the columns estimate --contacts writes too
    for name in ("estimate.csv", "estimate.png", "replay.html", "robot.urdf"):
        assert (out / name).stat().st_size > 0
    assert _gone(server)  # franky-sim stopped with the command


def test_franky_sim_dies_with_a_killed_command(tmp_path):
    process = _live(tmp_path / "run", "--duration", "60", "--no-page")
    try:
        lines = _wait_for(process, "franky-sim listening on")
        server = _server_pid(lines)
        time.sleep(1.0)  # real time: the command connects and starts holding
        process.kill()  # SIGKILL: no clean-up runs in the command
        process.wait(10)
        assert _gone(server)
    finally:
        process.kill()
    assert not (tmp_path / "run").exists()  # nothing half-written
