"""The README's usage snippet runs and prints what the README says it prints."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"


def test_usage_snippet_prints_what_readme_shows():
    text = README.read_text()
    usage = text[text.index("## Usage") :]
    code = re.search(r"```python\n(.*?)```", usage, re.S).group(1)
    expected = re.search(r"prints\n\n```text\n(.*?)```", usage, re.S).group(1)
    assert len(code.strip().splitlines()) <= 12
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=120
    ).stdout
    assert out == expected


def test_robot_log_section_prints_what_readme_shows(tmp_path, monkeypatch, capsys):
    import shlex

    from ndo_pin.cli import main

    text = README.read_text()
    section = text[text.index("## Your robot's log") : text.index("## The observer family")]
    blocks = re.findall(r"```(\w+)\n(.*?)```", section, re.S)
    commands = [code for kind, code in blocks if kind == "bash"]
    outputs = [code for kind, code in blocks if kind == "text"]
    monkeypatch.chdir(tmp_path)
    exec(blocks[0][1], {})  # records the log: panda_bag/ and friction.json
    capsys.readouterr()
    assert len(commands) == len(outputs) == 2
    for command, expected in zip(commands, outputs, strict=True):
        argv = shlex.split(command)
        assert argv[:3] == ["python", "-m", "ndo_pin"]
        assert main(argv[3:]) == 0
        assert capsys.readouterr().out == expected
    namespace = {"ndo_pin": __import__("ndo_pin"), "json": __import__("json")}
    namespace["arm"] = namespace["ndo_pin"].load_model("panda_arm")
    exec(blocks[-1][1], namespace)  # the Python equivalent runs too
    assert namespace["estimate"].f_hat.shape[1] == 7
