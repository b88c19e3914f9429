"""``python -m ndo_pin identify``: logs in, readable JSON out; one-line errors, exit 2."""

from __future__ import annotations

import json

import numpy as np
import pytest
from _logs import record
from _robots import true_panda

import ndo_pin
from ndo_pin.cli import main


@pytest.fixture(scope="module")
def logs(tmp_path_factory):
    folder = tmp_path_factory.mktemp("identify")
    true, friction = true_panda()
    fit, held = folder / "free.csv", folder / "held.parquet"
    record(true, friction, 8.0, seed=1).write_csv(fit)
    record(true, friction, 4.0, seed=2).write_parquet(held)
    return folder, fit, held


def test_identify_writes_json_and_prints_the_report(logs, capsys):
    folder, fit, held = logs
    out = folder / "identified.json"
    status = main(
        ["identify", str(fit), "--robot", "panda_arm", "--out", str(out), "--validate", str(held)]
    )
    printed = capsys.readouterr().out
    assert status == 0
    assert "held out, identified" in printed and f"wrote {out}" in printed
    data = json.loads(out.read_text())
    assert data["robot"] == "panda_arm" and len(data["bodies"]) == 7
    loaded = ndo_pin.Identification.load(out)
    report = loaded.report
    assert np.all(np.array(report.rms_validate) * 5 < report.rms_validate_nominal)


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (
            ["missing.csv", "--robot", "panda_arm"],
            "expected a log file, missing.csv does not exist",
        ),
        (["{fit}", "--robot", "nobot"], "nobot"),
        (["{fit}", "--robot", "panda_arm", "--friction", "stiction"], "'stiction'"),
        (["{fit}", "--robot", "panda_arm", "--cutoff", "900"], "cut-off in"),
        (["{fit}", "--robot", "panda"], "missing"),  # the full Panda has the finger joints
        (["{fit}"], "--robot: expected a URDF path or a robot name"),
        (["--robot", "panda_arm"], "expected at least one FREE_LOG"),
    ],
)
def test_identify_bad_input_is_one_line_and_exit_2(logs, capsys, argv, message):
    folder, fit, _ = logs
    argv = [a.format(fit=fit) for a in argv]
    status = main(["identify", *argv, "--out", str(folder / "x.json")])
    err = capsys.readouterr().err
    assert status == 2
    assert len(err.strip().splitlines()) == 1 and message in err
    assert "Traceback" not in err and not (folder / "x.json").exists()
