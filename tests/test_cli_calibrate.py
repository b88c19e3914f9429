"""``calibrate``, and ``--drive-gains`` on ``estimate`` and ``identify``, on the simulated
UR5's RTDE recordings (tests/_current.py): what they print, one-line errors with exit 2."""

from __future__ import annotations

import contextlib
import io
import json
import re

import _current as ur
import numpy as np
import pytest

import ndo_pin
from ndo_pin.cli import main


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    ur.logs()  # writes the recordings
    folder = ur.folder()
    ur.nominal_gains().save(folder / "nominal.json")
    return folder


def _calibrate(folder, out, *extra):
    return main(
        ["calibrate", str(folder / "a_unloaded.csv"), str(folder / "a_loaded.csv"),
         "--robot", "ur5", "--mass", "2.8", "--frame", "tool0", "--out", str(out), *extra]
    )  # fmt: skip


@pytest.fixture(scope="module")
def calibrated(files):
    """(the gains file, what calibrate printed)."""
    out, printed = files / "gains.json", io.StringIO()
    with contextlib.redirect_stdout(printed):
        assert _calibrate(files, out, "--nominal", str(files / "nominal.json")) == 0
    return out, printed.getvalue()


@pytest.fixture(scope="module")
def gains_file(calibrated):
    return calibrated[0]


def test_calibrate_prints_the_gains_and_writes_them(calibrated):
    out, printed = calibrated
    assert "drive gains of ur5" in printed and f"wrote {out}" in printed
    assert re.search(
        r"shoulder_lift_joint\s+10\.0000\s+11\.\d{4}\s+0\.0\d{3}\s+\+1[34]\.\d\d%", printed
    )
    assert re.search(
        r"wrist_3_joint\s+4\.0000\s+4\.0000\s+not excited by the load: nominal kept", printed
    )
    assert "load COM estimated with the gains: (0.9" in printed
    data = json.loads(out.read_text())
    assert data["format"] == "ndo_pin drive gains v1" and data["load_mass"] == 2.8
    gains = ndo_pin.DriveGains.load(out)
    mask = np.array(gains.calibrated)
    assert np.all(np.abs(gains.k / ur.K_TRUE - 1.0)[mask] < 0.01)


def test_estimate_with_drive_gains_weighs_the_held_out_load(files, gains_file, capsys, tmp_path):
    status = main(
        ["estimate", str(files / "b_heavy.csv"), "--robot", "ur5", "--gain", "20", "--no-page",
         "--drive-gains", str(gains_file), "--payload-frame", "tool0",
         "--payload-baseline", str(files / "b_unloaded.csv"), "--out", str(tmp_path / "est")]
    )  # fmt: skip
    printed = capsys.readouterr().out
    assert status == 0
    assert "torques from motor currents with drive gains" in printed
    mass = float(re.search(r"payload at tool0: mass (\d+\.\d+) ±", printed).group(1))
    assert abs(mass / 4.0 - 1.0) < 0.02


def test_identify_keeps_the_gains_and_estimate_uses_them(files, gains_file, capsys, tmp_path):
    out = tmp_path / "identified.json"
    status = main(
        ["identify", str(files / "a_unloaded.csv"), "--robot", "ur5", "--out", str(out),
         "--drive-gains", str(gains_file), "--no-inertia", "--velocity-scale", "0.05"]
    )  # fmt: skip
    printed = capsys.readouterr().out
    assert status == 0 and "torques from motor currents with the drive gains" in printed
    found = ndo_pin.Identification.load(out)
    np.testing.assert_array_equal(found.drive_gains.k, ndo_pin.DriveGains.load(gains_file).k)
    status = main(
        ["estimate", str(files / "b_light.csv"), "--robot", "ur5", "--identified", str(out),
         "--no-page", "--out", str(tmp_path / "est")]
    )  # fmt: skip
    assert status == 0 and "torques from motor currents" in capsys.readouterr().out


def _error(capsys, argv):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1
    return err


def test_bad_input_is_one_line_and_exit_2(files, gains_file, capsys, tmp_path):
    err = _error(capsys, ["estimate", str(files / "b_heavy.csv"), "--robot", "ur5",
                          "--no-page", "--out", str(tmp_path / "x")])  # fmt: skip
    assert "the log has motor currents [A] and no torques: pass --drive-gains FILE" in err
    err = _error(capsys, ["calibrate", str(files / "a_unloaded.csv"), str(files / "b_light.csv"),
                          "--robot", "ur5", "--mass", "1.5", "--frame", "tool0",
                          "--nominal", str(files / "nominal.json"),
                          "--out", str(tmp_path / "g.json")])  # fmt: skip
    assert "expected two runs of the same trajectory" in err
    err = _error(capsys, ["calibrate", str(files / "a_unloaded.csv"), str(files / "a_loaded.csv"),
                          "--robot", "ur5", "--mass", "6", "--frame", "tool0",
                          "--nominal", str(files / "nominal.json"),
                          "--out", str(tmp_path / "g.json")])  # fmt: skip
    assert "a load mass of 6 kg contradicts the data" in err
    err = _error(capsys, ["calibrate", "u.csv", "l.csv", "--robot", "ur5", "--mass", "1",
                          "--frame", "tool0", "--nominal-k", "1", "2",
                          "--out", str(tmp_path / "g.json")])  # fmt: skip
    assert "--nominal-k: expected 6 gains (one per joint), got 2" in err
    err = _error(capsys, ["calibrate", "u.csv", "l.csv", "--robot", "ur5", "--mass", "1",
                          "--frame", "hand", "--out", str(tmp_path / "g.json")])  # fmt: skip
    assert "--frame: the robot has no frame 'hand'" in err
    err = _error(capsys, ["estimate", str(files / "b_heavy.csv"), "--robot", "ur5", "--no-page",
                          "--drive-gains", str(tmp_path / "none.json"),
                          "--out", str(tmp_path / "x")])  # fmt: skip
    assert "--drive-gains: expected a drive gains JSON file" in err and "does not exist" in err
    assert not (tmp_path / "g.json").exists()
