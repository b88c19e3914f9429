"""The README's "Your robot's log" commands (identify, payload, contacts) print what it shows."""

from __future__ import annotations

import re
import shlex

import numpy as np
from _pages import section


def section_blocks() -> list[tuple[str, str]]:
    return re.findall(r"```(\w+)\n(.*?)```", section("README", "## Your robot's log"), re.S)


def test_identification_section_prints_what_readme_shows(tmp_path, monkeypatch, capsys):
    from ndo_pin.cli import main

    blocks = section_blocks()
    commands = [code for kind, code in blocks if kind == "bash"]
    outputs = [code for kind, code in blocks if kind == "text"]
    monkeypatch.chdir(tmp_path)
    exec(blocks[0][1], {})  # records free.csv, held.csv, loaded.csv, pushed.csv
    capsys.readouterr()
    assert len(commands) == len(outputs) == 3
    for command, expected in zip(commands, outputs, strict=True):
        argv = shlex.split(command)
        assert argv[:3] == ["python", "-m", "ndo_pin"]
        assert main(argv[3:]) == 0
        assert capsys.readouterr().out == expected
    # the prose: "the held-out torque error drops 74–138×" (of the unrounded report)
    from ndo_pin.identification import Identification

    report = Identification.load(tmp_path / "identified.json").report
    drop = np.divide(report.rms_validate_nominal, report.rms_validate)
    print("held-out drop", np.round(drop, 1))
    assert 73.5 <= drop.min() and drop.max() <= 138.0
    # "--localize puts it on the hand's surface, on the force's vertical line through the
    # hand's origin (within 6 mm)": the point against the origin at the residual's peak
    import pinocchio as pin

    import ndo_pin
    from ndo_pin.logs import read_log

    identified = Identification.load(tmp_path / "identified.json", "panda_arm")
    log = read_log(tmp_path / "pushed.csv")
    observer = ndo_pin.MomentumObserver(identified.model, 100.0, friction=identified.friction)
    estimate = ndo_pin.estimate(observer, log)
    (event,) = ndo_pin.detect_contacts(
        estimate, quiet=(0.5, 5.0), model=identified.model, log=log, localize=True
    )
    peak = event.localization.samples.t[event.localization.peak_index]
    model = ndo_pin.load_model("panda_arm")
    data = model.createData()
    pin.framesForwardKinematics(model, data, log.q[np.searchsorted(log.t, peak)])
    origin = data.oMf[model.getFrameId("panda_hand")].translation
    off_line = np.linalg.norm(event.point[:2] - origin[:2])
    print(f"hand push: {1000 * off_line:.1f} mm off the line of action")
    assert event.link == "panda_hand" and off_line <= 6e-3  # 5.7 mm measured
    assert abs(np.linalg.norm(event.force) - 40.0) <= 2.5  # "41.6 N for the 40 pushed"
