"""The README's "On a live robot" section: its commands parse, and its printed output has the
format that ``python -m ndo_pin live --sim`` prints.

The numbers in the README come from one real run (franky-sim, in real time); a run here
cannot repeat them (the robot's clock, the host address), so each printed line is compared by
its shape: numbers and runs of spaces stand for any number and any run of spaces. The run
here waits on real time: franky-sim's start and a 3 s hold with one push (~10 s idle).
"""

from __future__ import annotations

import re
import shlex

import pytest
from _pages import section


def _section() -> str:
    return section("README", "## On a live robot")


def _shape(line: str) -> str:
    """The line with every number (its sign too) a "#", spaces collapsed, no output folder,
    and the link a contact is placed on a "<link>" (which link depends on the seeded push)."""
    if line.startswith("wrote "):
        line = line.rsplit(" to ", 1)[0]
    line = re.sub(r"\bon \w+ at \(", "on <link> at (", line)
    return re.sub(r"\s+", " ", re.sub(r"[-+]?\d+(?:\.\d+)?", "#", line)).strip()


def _blocks(kind: str) -> list[str]:
    return re.findall(rf"```{kind}\n(.*?)```", _section(), re.S)


def _needs_the_live_command() -> None:
    from ndo_pin.cli import COMMANDS

    if "live" not in COMMANDS:
        pytest.skip("ndo_pin.cli has no live command (ndo_pin/cli/live.py) in this tree")


def test_the_commands_are_the_cli_s():
    from ndo_pin.cli import build_parser

    _needs_the_live_command()
    (commands,) = _blocks("bash")
    lines = commands.strip().splitlines()
    assert [shlex.split(line)[3] for line in lines] == ["live", "identify", "live"]
    parser = build_parser()
    for line in lines:
        argv = shlex.split(line)
        assert argv[:3] == ["python", "-m", "ndo_pin"]
        parser.parse_args(argv[3:])  # exits 2 on an unknown option
    assert "--sim" in lines[0] and "--sim" in lines[2]


def test_the_printed_lines_have_the_format_of_a_real_run(tmp_path, capsys):
    pytest.importorskip("franky", reason="franky-control has wheels for Linux x86_64 only")
    pytest.importorskip("franky_sim", reason="franky-sim is not installed")
    _needs_the_live_command()
    from ndo_pin.cli import main

    excite, watch = _blocks("text")
    argv = ["live", "--sim", "--duration", "3", "--quiet", "0.5", "--sim-pushes", "1", "--localize",
            "--out", str(tmp_path / "run")]  # fmt: skip
    assert main(argv) == 0
    printed = [_shape(line) for line in capsys.readouterr().out.splitlines() if line.strip()]
    shown = {_shape(line) for line in watch.splitlines() if line.strip()}
    assert set(printed) <= shown, set(printed) - shown
    # the opening line, the summary and the files written, the same in both blocks
    (done,) = [line for line in printed if line.startswith("done:")]
    for block in (excite, watch):
        lines = [_shape(line) for line in block.splitlines() if line.strip()]
        assert lines[0] == printed[0] and lines[-1] == printed[-1] and done in lines
