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
