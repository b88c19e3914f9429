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
            "missing.csv: no such log file",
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


@pytest.fixture(scope="module")
def identified_file(logs):
    folder, fit, _ = logs
    out = folder / "identified.json"
    if not out.exists():
        assert main(["identify", str(fit), "--robot", "panda_arm", "--out", str(out)]) == 0
    return out


def test_estimate_with_identified_model_payload_and_contacts(logs, identified_file, capsys):
    from _logs import push

    from ndo_pin.sim import Payload

    folder = logs[0]
    true, friction = true_panda()
    loaded = folder / "loaded.csv"
    payload = Payload(2.0, "panda_hand_tcp", (0.02, -0.01, 0.06), (0.002,) * 3)
    record(true, friction, 6.0, seed=11, payload=payload).write_csv(loaded)
    pushed = folder / "pushed.parquet"
    record(true, friction, 6.0, seed=5, contacts=[push(4, 4.0, seed=5)]).write_parquet(pushed)
    common = ["--robot", "panda_arm", "--identified", str(identified_file), "--no-page"]
    common += ["--gain", "100"]
    frame = ["--payload-frame", "panda_hand_tcp"]
    status = main(["estimate", str(loaded), *common, *frame, "--out", str(folder / "a")])
    printed = capsys.readouterr().out
    assert status == 0, printed
    line = next(x for x in printed.splitlines() if x.startswith("payload at panda_hand_tcp"))
    mass = float(line.split("mass ")[1].split(" ")[0])
    assert abs(mass - 2.0) < 0.06  # 3 %
    contacts = ["--contacts", "--quiet", "0.5", "3.5"]
    status = main(["estimate", str(pushed), *common, *contacts, "--out", str(folder / "b")])
    printed = capsys.readouterr().out
    assert status == 0, printed
    assert "1 contact event(s)" in printed and "on the link of panda_joint4" in printed
    assert (folder / "b" / "contacts.png").is_file()


def test_estimate_refuses_an_unknown_payload_frame(logs, identified_file, capsys):
    folder, fit, _ = logs
    status = main(
        [
            "estimate",
            str(fit),
            "--robot",
            "panda_arm",
            "--identified",
            str(identified_file),
            "--payload-frame",
            "nope",
            "--out",
            str(folder / "c"),
        ]
    )
    err = capsys.readouterr().err
    assert status == 2 and "--payload-frame: the robot has no frame 'nope'" in err
    assert not (folder / "c").exists()
