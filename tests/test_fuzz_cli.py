"""Fuzz of the command line (issue 18): every command with bad arguments and bad files, and
SIGINT/SIGTERM during writes and studies.

Each bad case must end in ONE line on stderr and exit status 2, print nothing on stdout,
leave no file behind, and take no longer than its deadline. Outcomes are counted per
category: ``foreign`` (an exception that escaped ``main``: a traceback in a terminal),
``silent`` (exit 0 on bad input), ``hang`` (past the deadline), ``noisy`` (more than one
line, or a status other than 2), ``leftover`` (files created), ``orphan`` (a process of a
killed run still alive). The CI mode runs a fixed list in-process (``main``), two real
``python -m ndo_pin`` runs on bad input and six interrupted or killed ones (these wait on
real time, mostly the interpreter's start); ``NDO_FUZZ_CLI=long`` adds every pair of bad
options and seeded random mutations of the friction file (``NDO_FUZZ_CLI_EXAMPLES``,
default 400).
"""

from __future__ import annotations

import collections
import contextlib
import itertools
import json
import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from _procs import children as _children
from _procs import group as _group

import ndo_pin.sim as sim
from ndo_pin.cli import main
from ndo_pin.logs import record

ROOT = Path(__file__).resolve().parents[1]
LONG = os.environ.get("NDO_FUZZ_CLI", "") == "long"
EXAMPLES = int(os.environ.get("NDO_FUZZ_CLI_EXAMPLES", "400"))
DEADLINE = 120  # [s] per in-process case: a hang is counted, not waited for


class Hang(BaseException):
    """The case ran past its deadline."""


@pytest.fixture(scope="module")
def box(tmp_path_factory, arm3r):
    """A folder with one good log, one good friction file and every kind of bad file."""
    d = tmp_path_factory.mktemp("fuzz")
    log = record(sim.simulate(sim.FRICTION_PAYLOAD, duration=0.3), arm3r, rate=500.0)
    log.write_csv(d / "good.csv")
    (d / "friction.json").write_text(json.dumps(sim.FRICTION_PAYLOAD.friction.to_dict()))
    (d / "empty.csv").write_bytes(b"")
    (d / "empty.json").write_bytes(b"")
    (d / "list.json").write_text("[1, 2]")
    (d / "binary.csv").write_bytes(bytes(range(256)) * 4)
    (d / "binary.json").write_bytes(b"\xff\xfe\x00garbage")
    (d / "short.json").write_text(json.dumps({"coulomb": [1.0], "viscous": [1.0]}))
    (d / "nan.json").write_text('{"coulomb": [NaN, 1, 1], "viscous": [1, 1, 1]}')
    (d / "garbage.urdf").write_text("<robot name='x'><link name=")
    (d / "folder").mkdir()
    (d / "afile").write_text("x")
    study = d / "spoilt-study"
    (study / "parts").mkdir(parents=True)
    (study / "study.json").write_text("")
    listed = d / "listed-study"
    (listed / "parts").mkdir(parents=True)
    (listed / "study.json").write_text("[]")
    part = d / "part-study"
    (part / "parts").mkdir(parents=True)
    (part / "parts" / "part-0000000.parquet").write_bytes(b"PAR1 not parquet PAR1")
    return d


def _estimate(d, *extra):
    return ["estimate", str(d / "good.csv"), "--robot", "arm3r", "--no-page", "--out",
            str(d / "out-e"), *extra]  # fmt: skip


def _study(d, *extra):
    return ["study", "--samples", "1", "--no-figure", "--out", str(d / "out-s"), *extra]


BAD_OPTIONS = {
    # command -> (option, bad value) pairs; {d} is the fuzz folder
    "estimate": [
        ("LOG", "{d}/none.csv"), ("LOG", "{d}/folder"), ("LOG", "{d}/empty.csv"),
        ("LOG", "{d}/binary.csv"), ("LOG", "{d}/list.json"), ("--robot", "nosuchrobot"),
        ("--robot", "{d}/garbage.urdf"), ("--robot", "{d}/folder"), ("--friction", "{d}/none"),
        ("--friction", "{d}/empty.json"), ("--friction", "{d}/list.json"),
        ("--friction", "{d}/binary.json"), ("--friction", "{d}/short.json"),
        ("--friction", "{d}/nan.json"), ("--friction", "{d}/folder"),
        ("--identified", "{d}/empty.json"), ("--identified", "{d}/list.json"),
        ("--identified", "{d}/friction.json"), ("--identified", "{d}/binary.json"),
        ("--gain", "-1"), ("--gain", "nan"), ("--gain", "x"), ("--gain", "1e309"),
        ("--out", "{d}/afile"), ("--out", "{d}/afile/sub"), ("--out", ""),
        ("--payload-frame", "nosuchframe"), ("--payload-start", "-1"),
        ("--quiet", "x"), ("--observer", "luenberger"),
    ],
    "study": [
        ("--samples", "0"), ("--samples", "x"), ("--samples", "-1"), ("--workers", "0"),
        ("--chunk-size", "0"), ("--seed", "-1"), ("--scheduler", "threads"),
        ("--scheduler", "tcp://127.0.0.1:1"), ("--scheduler", "tcp://nohost"),
        ("--out", "{d}/afile"), ("--out", "{d}/spoilt-study"), ("--out", "{d}/listed-study"),
        ("--out", "{d}/part-study"), ("--robot", "nosuchrobot"),
    ],
    "bench": [
        ("--batch-samples", "1"), ("--batch-samples", "-1"), ("--models", "nosuchrobot"),
        ("--number", "0"), ("--repeat", "x"), ("--engine-runs", "-1"),
    ],
    "reproduce": [
        ("--out", "{d}/afile"), ("--duration", "0"), ("--duration", "nan"), ("--jobs", "0"),
        ("--dpi", "0"), ("--format", "gif"),
    ],
    "demo": [("--duration", "0"), ("--duration", "1e9"), ("--gain", "0"), ("--payload", "-1")],
    "identify": [
        ("LOG", "{d}/none.csv"), ("LOG", "{d}/binary.csv"), ("--robot", "nosuchrobot"),
        ("--out", "{d}/folder"), ("--out", "{d}/afile/x.json"), ("--cutoff", "0"),
        ("--velocity-scale", "-1"), ("--friction", "nosuchmodel"),
    ],
}  # fmt: skip


def _argv(d: Path, command: str, bad: list[tuple[str, str]]) -> list[str]:
    """A cheap valid call of ``command`` with the given (option, value) pairs replaced."""
    base = {
        "estimate": _estimate(d),
        "study": _study(d),
        "bench": ["bench", "--models", "arm3r", "--number", "5", "--repeat", "1",
                  "--engine-runs", "0", "--certify-runs", "0", "--batch-samples", "0"],
        "reproduce": ["reproduce", "--out", str(d / "out-r"), "--duration", "0.2",
                      "--no-figures", "--no-viewer"],
        "demo": ["demo", "--duration", "0.05"],
        "identify": ["identify", str(d / "good.csv"), "--robot", "arm3r", "--out",
                     str(d / "out-i.json")],
    }[command]  # fmt: skip
    argv = list(base)
    for option, value in bad:
        value = value.format(d=d)
        if option == "LOG":
            argv[1] = value
        elif option in argv:
            argv[argv.index(option) + 1] = value
        else:
            argv += [option, value]
    return argv


def _tree(d: Path) -> set[str]:
    return {str(p.relative_to(d)) for p in d.rglob("*")}


def _outcome(argv: list[str], d: Path, capsys) -> tuple[str, str]:
    """(category, detail) of one in-process run on bad input."""
    before = _tree(d)
    previous = signal.signal(signal.SIGALRM, lambda *_: (_ for _ in ()).throw(Hang()))
    signal.alarm(DEADLINE)
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse's own exit
        code = exc.code
    except Hang:
        code = "hang"
    except BaseException as exc:
        code = f"{type(exc).__name__}: {exc}"
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)
    out, err = capsys.readouterr()
    lines = [line for line in err.splitlines() if line.strip()]
    created = _tree(d) - before
    for name in created:  # leave the box as it was for the next case
        path = d / name
        if path.is_file():
            path.unlink()
    for name in sorted(created, reverse=True):
        with contextlib.suppress(OSError):
            (d / name).rmdir()
    if code == "hang":
        return "hang", ""
    if isinstance(code, str):
        return "foreign", code[:200]
    if code == 0:
        return "silent", out[-200:]
    if code != 2 or len(lines) != 1 or out.strip() or "Traceback" in err:
        return "noisy", f"status {code}, stdout {out[:100]!r}, stderr {err[:300]!r}"
    if created:
        return "leftover", str(sorted(created))
    return "ok", lines[0]


def _report(cases, d, capsys) -> collections.Counter:
    counts: collections.Counter = collections.Counter()
    failures = []
    for argv in cases:
        category, detail = _outcome(argv, d, capsys)
        counts[category] += 1
        if category != "ok":
            failures.append(f"{category}: {' '.join(argv[:1] + argv[2:])[:160]} -> {detail}")
    with capsys.disabled():
        print(f"\nCLI fuzz: {len(cases)} runs, {dict(counts)}")
    assert not failures, "\n".join(failures)
    return counts


@pytest.mark.parametrize("command", sorted(BAD_OPTIONS))
def test_every_command_refuses_each_bad_option_in_one_line(box, command, capsys):
    cases = [_argv(box, command, [bad]) for bad in BAD_OPTIONS[command]]
    if LONG:  # every pair of bad options: the first one found is reported, in one line
        cases += [_argv(box, command, list(p)) for p in itertools.combinations(
            BAD_OPTIONS[command], 2) if p[0][0] != p[1][0]]  # fmt: skip
    _report(cases, box, capsys)


def _mutate(data: bytes, rng: random.Random) -> bytes:
    how = rng.randrange(4)
    if how == 0 and data:  # truncate
        return data[: rng.randrange(len(data))]
    if how == 1 and data:  # flip bits
        raw = bytearray(data)
        for _ in range(rng.randint(1, 8)):
            raw[rng.randrange(len(raw))] ^= 1 << rng.randrange(8)
        return bytes(raw)
    if how == 2:  # random bytes
        return bytes(rng.randrange(256) for _ in range(rng.randint(0, 64)))
    return data.replace(b"1", b"-").replace(b"0", b"[")  # structure mangled


@pytest.mark.skipif(not LONG, reason="NDO_FUZZ_CLI=long")
def test_mutated_input_files_never_traceback(box, capsys):
    """Mutated friction and study files: exit 0 is allowed (a mutation may stay valid)."""
    rng = random.Random(18)
    friction = (box / "friction.json").read_bytes()
    counts: collections.Counter = collections.Counter()
    failures = []
    for k in range(EXAMPLES):
        (box / "mutant.json").write_bytes(_mutate(friction, rng))
        argv = _estimate(box, "--friction", str(box / "mutant.json"))
        category, detail = _outcome(argv, box, capsys)
        if category == "silent":
            category = "ran"  # a valid mutation ran: not a failure, no leftovers by design
        counts[category] += 1
        if category not in ("ok", "ran"):
            failures.append(f"{k}: {category}: {detail}")
    with capsys.disabled():
        print(f"\nmutated friction files: {EXAMPLES} runs, {dict(counts)}")
    assert not failures, "\n".join(failures[:20])


def _default_sigint() -> None:
    # A shell's background job starts with SIGINT ignored, and Python keeps an ignored
    # SIGINT ignored: the tests that send one would then see a run that never hears it.
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _python(args, **kwargs):
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.Popen(
        [sys.executable, "-m", "ndo_pin", *args], cwd=ROOT, env=env, stdout=subprocess.PIPE,
        stderr=subprocess.PIPE, text=True, start_new_session=True,
        preexec_fn=_default_sigint, **kwargs,
    )  # fmt: skip


def test_a_real_run_on_bad_input_prints_one_line(box):
    # the two that printed a table, or waited 30 s, before their error (in-process: the rest)
    for argv in (_argv(box, "bench", [("--batch-samples", "1")]),
                 _argv(box, "study", [("--scheduler", "tcp://127.0.0.1:1")])):  # fmt: skip
        start = time.perf_counter()
        process = _python(argv)
        out, err = process.communicate(timeout=120)
        assert (process.returncode, out) == (2, ""), err
        assert len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
        assert time.perf_counter() - start < 60  # the Dask probe takes 2 s, not 30
    assert not (box / "out-s").exists() and not (box / "out-e").exists()


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGINT])
def test_an_interrupted_process_study_leaves_no_worker(tmp_path, signum):
    # Waits on real time: until the pool's workers exist, then for the exit (about 10 s).
    out = tmp_path / "s"
    argv = ["study", "--samples", "6", "--chunk-size", "1", "--scheduler", "processes"]
    process = _python([*argv, "--workers", "2", "--no-figure", "--out", str(out)])
    deadline = time.monotonic() + 90
    while len(_children(process.pid)) < 2 and time.monotonic() < deadline:
        time.sleep(0.05)
    assert len(_children(process.pid)) >= 2, "the pool never started"
    time.sleep(1.0)  # the workers are inside their first sample
    process.send_signal(signum)
    _, err = process.communicate(timeout=60)  # pipes close: no worker holds them
    code, word = {signal.SIGTERM: (143, "terminated"), signal.SIGINT: (130, "interrupted")}[signum]
    assert process.returncode == code, err
    assert err.strip().splitlines()[-1].endswith(f"study: {word}"), err
    assert "Traceback" not in err, err
    assert _group(process.pid) == [], "orphaned workers"
    assert not list(out.rglob("*.tmp")), "a half-written part"


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGINT])
def test_an_interrupt_during_estimates_write_leaves_no_staging_folder(box, tmp_path, signum):
    # Waits on real time: polls for the staging folder, then signals the run inside it.
    out = tmp_path / "OUT"
    argv = ["estimate", str(box / "good.csv"), "--robot", "arm3r", "--no-page", "--contacts",
            "--quiet", "0", "0.1"]  # fmt: skip
    process = _python([*argv, "--out", str(out)])  # the page is slow; contacts.png is a figure
    deadline = time.monotonic() + 90
    while time.monotonic() < deadline and process.poll() is None:
        if any(p.name.startswith(".OUT-") for p in tmp_path.iterdir()):
            process.send_signal(signum)
            break
        time.sleep(0.002)
    _, err = process.communicate(timeout=60)
    assert "Traceback" not in err, err
    left = sorted(p.name for p in tmp_path.iterdir())
    if process.returncode == 0:  # the write won the race: a complete folder, nothing hidden
        assert left == ["OUT"], left
    else:
        assert process.returncode == {signal.SIGTERM: 143, signal.SIGINT: 130}[signum], err
        assert left == [], left  # no staging folder, and --out was never half filled


def test_a_reused_out_holds_only_this_runs_files(box, tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    (out / "notes.txt").write_text("the user's")  # not the command's: kept
    first = ["estimate", str(box / "good.csv"), "--robot", "arm3r", "--out", str(out)]
    assert main([*first, "--contacts", "--quiet", "0", "0.1"]) == 0
    assert {"replay.html", "contacts.png"} <= {p.name for p in out.iterdir()}
    assert main([*first, "--no-page"]) == 0
    capsys.readouterr()
    assert sorted(p.name for p in out.iterdir()) == [
        "estimate.csv", "estimate.parquet", "estimate.png", "notes.txt"
    ]  # fmt: skip
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]  # no staging folder


def test_the_readme_states_this_files_counts():
    # the counts are stated on docs/reliability.md
    text = " ".join((ROOT / "docs" / "reliability.md").read_text(encoding="utf-8").split())
    cases = sum(len(v) for v in BAD_OPTIONS.values())
    assert f"every command with {cases} bad arguments and files" in text
    assert "NDO_FUZZ_CLI=long NDO_FUZZ_CLI_EXAMPLES=400" in text
    assert LONG or EXAMPLES == 400


def test_pool_workers_die_with_a_sigkilled_caller():
    # Waits on real time: for the workers to start, then up to 10 s for them to go.
    code = (
        "import time; from ndo_pin.study.execution import run_tasks;"
        " list(run_tasks(time.sleep, [(60,), (60,)], 'processes', 2))"
    )
    process = subprocess.Popen(
        [sys.executable, "-c", code], env={**os.environ, "PYTHONPATH": str(ROOT)},
        start_new_session=True,
    )  # fmt: skip
    deadline = time.monotonic() + 60
    while len(_children(process.pid)) < 2 and time.monotonic() < deadline:
        time.sleep(0.05)
    assert len(_children(process.pid)) >= 2, "the pool never started"
    time.sleep(0.5)  # past the initializer
    process.kill()  # no handler runs: only the kernel's parent-death signal is left
    process.wait(timeout=10)
    deadline = time.monotonic() + 10
    while _group(process.pid) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert _group(process.pid) == [], "workers outlived a SIGKILLed caller"
