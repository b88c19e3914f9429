"""The command line: what demo and bench print, and the error contract of every command.

Bad input (an argument out of range, an unusable output folder, an unknown model) ends in
ONE line on stderr saying what was wrong and what is expected, exit status 2, no traceback,
and before any work starts. Most cases run ``main`` in-process (cheap); two go through a
real ``python -m ndo_pin`` to show that no traceback reaches the terminal.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import warnings

import numpy as np
import pytest

import ndo_pin.bench
import ndo_pin.demo
import ndo_pin.reproduction.run
from ndo_pin import cli
from ndo_pin.__main__ import main
from ndo_pin.bench import bench_model, format_table
from ndo_pin.cli import args as cli_args
from ndo_pin.demo import run_demo
from ndo_pin.errors import InvalidInputError


def run_cli(argv, capsys):
    """(exit status, stdout, stderr) of ``main(argv)``."""
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse's own exit
        code = exc.code
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture
def no_work(monkeypatch):
    """Make any simulation or timing fail loudly: the checks must come first."""

    def started(*_args, **_kwargs):
        raise AssertionError("work started before the arguments were checked")

    monkeypatch.setattr(ndo_pin.reproduction.run, "run_case", started)
    monkeypatch.setattr(ndo_pin.demo, "run_demo", started)
    monkeypatch.setattr(ndo_pin.bench, "bench_model", started)


def test_demo_estimate_tracks_the_truth():
    result = run_demo(duration=2.0)
    late = result.t >= 1.0
    rms_error = np.sqrt(np.mean((result.f_hat - result.f_dis)[late] ** 2, axis=0))
    rms_dis = np.sqrt(np.mean(result.f_dis[late] ** 2, axis=0))
    assert np.all(rms_error < 0.15 * rms_dis)  # measured 8–12 %


def test_bench_row_and_table():
    row = bench_model("arm3r", number=50, repeat=2)
    assert row.nv == 3
    assert min(row.aba_us, row.default_us, row.implicit_us, row.textbook_us) > 0
    table = format_table([row])
    assert table.count("\n") == 2 and "| arm3r | 3 |" in table


def test_bench_command_prints_one_row_per_model(capsys, monkeypatch):
    asked, real = [], ndo_pin.bench.bench_engine

    def shorter(duration, repeat):
        # the command's 10 s case, as 0.05 s (bench_engine has its own test): saves ~30 s
        asked.append((duration, repeat))
        return real(0.05, repeat)

    monkeypatch.setattr(ndo_pin.bench, "bench_engine", shorter)
    code, out, err = run_cli(
        [
            *("bench", "--models", "arm3r", "--number", "20", "--repeat", "1"),
            *("--engine-runs", "1", "--certify-runs", "0", "--batch-samples", "2000"),
            *("--live-duration", "0", "--contact-events", "0"),
        ],
        capsys,
    )
    assert (code, err) == (0, "")
    assert out.count("| arm3r | 3 |") == 1
    assert asked == [(10.0, 1)] and "closed loop, 0.05 s at 1 kHz" in out
    assert "batch estimate vs update loop, 2,000 samples, panda_arm (best of each):" in out


def test_demo_command_prints_the_instants_within_its_duration(capsys):
    code, out, err = run_cli(["demo", "--duration", "0.3", "--payload", "0"], capsys)
    assert (code, err) == (0, "")
    rows = [line for line in out.splitlines() if line.strip()[:1].isdigit()]
    assert [float(r.split("|")[0]) for r in rows] == [0.01, 0.1, 0.3]
    assert "0 kg unknown payload" in out and "RMS error" in out


BAD_INVOCATIONS = {
    # command line -> a fragment of the one-line message
    "no command": ([], "required: COMMAND"),
    "unknown command": (["fly"], "invalid choice: 'fly'"),
    "reproduce --jobs 0": (["reproduce", "--jobs", "0"], "--jobs: expected an integer from 1"),
    "reproduce --jobs x": (["reproduce", "--jobs", "x"], "expected an integer, got 'x'"),
    "reproduce --duration -1": (["reproduce", "--duration", "-1"], "finite number > 0"),
    "reproduce --duration 0": (["reproduce", "--duration", "0"], "finite number > 0, got '0'"),
    "reproduce --duration nan": (["reproduce", "--duration", "nan"], "got 'nan'"),
    "reproduce --duration inf": (["reproduce", "--duration", "inf"], "got 'inf'"),
    "reproduce --duration 1 (the transient)": (
        ["reproduce", "--duration", "1"],
        "--duration: expected a duration of at least 1.5 s (the metrics skip the first 1 s",
    ),
    "reproduce --format jpg": (["reproduce", "--format", "jpg"], "invalid choice: 'jpg'"),
    "reproduce --dpi 0": (["reproduce", "--dpi", "0"], "--dpi: expected an integer from 1 to 1200"),
    "reproduce --dpi 5000": (["reproduce", "--dpi", "5000"], "got '5000'"),
    "reproduce --out ''": (["reproduce", "--out", ""], "expected --out as a folder path, got ''"),
    "demo --gain 0": (["demo", "--gain", "0"], "--gain: expected a finite number > 0, got '0'"),
    "demo --gain nan": (["demo", "--gain", "nan"], "got 'nan'"),
    "demo --payload -5": (["demo", "--payload", "-5"], "--payload: expected a finite number >= 0"),
    "demo --payload inf": (["demo", "--payload", "inf"], "got 'inf'"),
    "demo --duration 0": (["demo", "--duration", "0"], "--duration: expected a finite number in"),
    "demo --duration 1e-4": (["demo", "--duration", "1e-4"], "[0.01, 3600]"),
    "bench --number 0": (["bench", "--number", "0"], "--number: expected an integer from 1"),
    "bench --repeat 0": (["bench", "--repeat", "0"], "--repeat: expected an integer from 1"),
    "bench --models nope": (["bench", "--models", "nope"], "--models: "),
    "bench --models arm3r nope": (["bench", "--models", "arm3r", "nope"], "'nope'"),
}


@pytest.mark.parametrize(("argv", "fragment"), BAD_INVOCATIONS.values(), ids=BAD_INVOCATIONS)
def test_bad_input_is_one_line_and_status_2_before_any_work(argv, fragment, capsys, no_work):
    code, out, err = run_cli(argv, capsys)
    assert code == 2
    assert out == ""  # nothing was run, nothing printed
    assert err.count("\n") == 1 and "Traceback" not in err, err
    assert err.startswith("python -m ndo_pin"), err
    assert fragment in err, err


def test_output_folder_that_is_a_file_or_under_a_file(tmp_path, capsys, no_work):
    file = tmp_path / "metrics.txt"
    file.write_text("not a folder")
    for out, fragment in (
        (file, f"expected --out to be a folder, but {file} is a file"),
        (file / "sub", f"{file / 'sub'} lies under the file {file}"),
        ("/proc/ndo-pin-out", "expected --out to be a folder that can be written to"),
    ):
        code, stdout, err = run_cli(["reproduce", "--out", str(out), "--duration", "2"], capsys)
        assert (code, stdout, err.count("\n")) == (2, "", 1), err
        assert fragment in err, err


UNWRITABLE_OUTPUTS = {
    # command line ({file}: an existing file) -> a fragment of the one-line message; the
    # log need not exist: outputs are checked first, and nothing may be created
    "estimate --out ''": (["estimate", "x.csv", "--out", ""], "expected --out as a folder path"),
    "estimate --out file": (["estimate", "x.csv", "--out", "{file}"], "{file} is a file"),
    "estimate --out file/sub": (["estimate", "x.csv", "--out", "{file}/sub"], "under the file"),
    "estimate --out /proc/x": (["estimate", "x.csv", "--out", "/proc/x"], "can be written to"),
    "estimate --friction folder": (
        ["estimate", "x.csv", "--out", "out", "--friction", "."],
        "--friction: cannot read . (Is a directory)",
    ),
    "identify --out folder": (["identify", "x.csv", "--out", "."], "but . is a folder"),
    "identify --out ''": (["identify", "x.csv", "--out", ""], "but . is a folder"),
    "identify --out file/x.json": (
        ["identify", "x.csv", "--out", "{file}/x.json"],
        "existing folder, {file} is a file",
    ),
    "identify --out missing/x.json": (
        ["identify", "x.csv", "--out", "missing/x.json"],
        "existing folder, missing does not exist",
    ),
    "identify --out /proc/x.json": (
        ["identify", "x.csv", "--out", "/proc/x.json"],
        "expected the folder of --out to be a folder that can be written to; /proc cannot",
    ),
}


@pytest.mark.parametrize(("argv", "fragment"), UNWRITABLE_OUTPUTS.values(), ids=UNWRITABLE_OUTPUTS)
def test_unusable_outputs_fail_first_and_create_nothing(
    argv, fragment, tmp_path, monkeypatch, capsys
):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "file.txt").write_text("not a folder")
    argv = [a.format(file="file.txt") for a in argv]
    if "--robot" not in argv:
        argv += ["--robot", "arm3r"]
    code, out, err = run_cli(argv, capsys)
    assert (code, out, err.count("\n")) == (2, "", 1), err
    assert fragment.format(file="file.txt") in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file.txt"]


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_output_folder_without_write_permission(tmp_path, capsys, no_work):
    locked = tmp_path / "locked"
    locked.mkdir(mode=0o500)
    code, _, err = run_cli(["reproduce", "--out", str(locked / "out")], capsys)
    assert code == 2 and "cannot (Permission denied)" in err


def test_an_ndo_error_from_the_work_is_one_line_too(monkeypatch, capsys):
    def broken(*_args, **_kwargs):
        raise InvalidInputError("expected something\nover two lines")

    monkeypatch.setattr(ndo_pin.demo, "run_demo", broken)
    code, out, err = run_cli(["demo"], capsys)
    assert code == 2 and out == ""
    assert err == "python -m ndo_pin demo: error: expected something over two lines\n"


def test_warnings_wait_for_the_command_and_never_join_an_error(monkeypatch, capsys):
    # e.g. LogCleaningWarning from a messy log read before an unknown --robot is found
    real = ndo_pin.demo.run_demo

    def warns(*args, fail=False, **kwargs):
        warnings.warn("dropped 1 of 151 rows\n(1 malformed)", UserWarning, stacklevel=1)
        if fail:
            raise InvalidInputError("expected a robot name, got 'nobot'")
        return real(*args, **kwargs)

    monkeypatch.setattr(ndo_pin.demo, "run_demo", lambda *a, **k: warns(*a, fail=True, **k))
    code, out, err = run_cli(["demo"], capsys)
    assert (code, out) == (2, "")
    assert err == "python -m ndo_pin demo: error: expected a robot name, got 'nobot'\n"
    monkeypatch.setattr(ndo_pin.demo, "run_demo", warns)
    code, out, err = run_cli(["demo", "--duration", "0.05"], capsys)
    assert code == 0 and "RMS error" in out
    assert err == "python -m ndo_pin demo: warning: dropped 1 of 151 rows (1 malformed)\n"


REFUSAL = "Timed out trying to connect to tcp://127.0.0.1:1 after 30 s"  # a Dask address


def test_an_os_error_from_the_work_is_one_line_too(monkeypatch, capsys):
    def refused(*_args, **_kwargs):
        raise OSError(REFUSAL)

    monkeypatch.setattr(ndo_pin.demo, "run_demo", refused)
    code, out, err = run_cli(["demo"], capsys)
    assert (code, out) == (2, "")
    assert err == f"python -m ndo_pin demo: error: {REFUSAL}\n"


@pytest.mark.parametrize(
    ("argv", "fragment"),
    [(["reproduce", "--jobs", "0"], "--jobs"), (["demo", "--duration", "0"], "--duration")],
)
def test_no_traceback_reaches_the_terminal(argv, fragment):
    done = subprocess.run(
        [sys.executable, "-m", "ndo_pin", *argv], capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 2 and done.stdout == ""
    assert done.stderr.count("\n") == 1 and "Traceback" not in done.stderr, done.stderr
    assert fragment in done.stderr


def test_module_entry_point_prints_demo():
    out = subprocess.run(
        [sys.executable, "-m", "ndo_pin", "demo", "--duration", "0.5"],
        capture_output=True,
        text=True,
        check=True,
        timeout=120,
    ).stdout
    assert "NDO on the bundled 3R arm" in out and "RMS error" in out


REQUIRED_ARGUMENTS = {
    "estimate": ["LOG", "--robot", "NAME", "--out", "DIR"],
    "live": ["--sim", "--out", "DIR"],
}


def test_every_registered_command_has_the_module_interface():
    assert list(cli.COMMANDS) == sorted(cli.COMMANDS)
    parser = cli.build_parser()
    for name, module_name in cli.COMMANDS.items():
        module = sys.modules[module_name]
        assert callable(module.add_arguments) and callable(module.run), name
        assert module.__doc__ and module.__doc__.strip(), f"{module_name} needs a docstring"
        required = REQUIRED_ARGUMENTS.get(name, [])
        assert parser.parse_args([name, *required]).run is module.run


def test_a_command_is_one_registry_line(monkeypatch, capsys):
    """How other commands plug in: a module with add_arguments and run, one COMMANDS line."""
    import types

    module = types.ModuleType("ndo_pin.cli.hello")
    module.__doc__ = "Say hello (a test command)."
    module.add_arguments = lambda p: p.add_argument("--times", type=cli_args.positive_int)
    module.run = lambda a: print("hello " * a.times) or 0
    monkeypatch.setitem(sys.modules, "ndo_pin.cli.hello", module)
    monkeypatch.setitem(cli.COMMANDS, "hello", "ndo_pin.cli.hello")
    assert run_cli(["hello", "--times", "2"], capsys)[:2] == (0, "hello hello \n")
    code, _, err = run_cli(["hello", "--times", "0"], capsys)
    assert code == 2 and "--times: expected an integer >= 1, got '0'" in err


def test_argument_types():
    assert cli_args.positive_float("2.5") == 2.5
    assert cli_args.non_negative_float("0") == 0.0
    assert cli_args.positive_int("3") == 3
    assert cli_args.float_between(1.0, 2.0)("2") == 2.0
    assert cli_args.int_between(1, 3)("1") == 1
    for parse, text in [
        (cli_args.positive_float, "-0.0"),
        (cli_args.positive_int, "1.5"),
        (cli_args.non_negative_float, "1e400"),
        (cli_args.float_between(0.0, 1.0, low_open=True), "0"),
    ]:
        with pytest.raises(argparse.ArgumentTypeError, match=f"got '{text}'"):
            parse(text)
    with pytest.raises(InvalidInputError, match="^--x: expected y$"):
        cli_args.fail("--x: expected y")


def test_the_top_level_description_names_every_command():
    from ndo_pin.cli import COMMANDS, DESCRIPTION

    assert [name for name in COMMANDS if name not in DESCRIPTION] == []
