"""Log-file fuzzing for ``read_log``: damaged copies of logs the package itself wrote.

A messy recorded log (``ndo_pin.logs.record``: jitter, repeated messages) is written in every
format the package writes (CSV, Parquet, ROS 2 sqlite3 and MCAP bags, a ROS 1 bag), then
each copy is truncated, bit-flipped or mutated (ranges deleted, duplicated, overwritten or
inserted; for the CSV also lines swapped, doubled or given bad fields). Each case is read in
a worker subprocess (many per worker), so a crash is counted and a per-case deadline turns
a hang into a count. Outcomes:

``refused``  an NdoError with a message;
``same``     read, equal to the read of the undamaged file (every array, name, start_ns);
``cleaned``  read, different, but with more rows counted as dropped than the undamaged read;
``warned``   read, different, with a ``LogEditWarning`` (a CSV of ndo_pin's own whose rows
             differ from its digests: edited or cut, said in the warning);
``crash``    the worker died on a signal;  ``hang``  no answer within the deadline;
``other``    any other exception;
``silent``   read, different from the undamaged file, with no more rows counted as dropped.

Run by ``tests/test_fuzz_logs.py``; ``python tests/_fuzz_logs.py N SEED`` prints the tally of
N cases per category.
"""

from __future__ import annotations

import random
import shutil
import sys
import tempfile
from collections import Counter
from pathlib import Path

from _fuzz_workers import run_in_workers
from _fuzz_workers import table as table_of
from _fuzz_workers import tally as tally_by

FORMATS = ("csv", "parquet", "sqlite3", "mcap", "ros1")
KINDS = ("truncate", "bitflip", "mutate")
CATEGORIES = tuple(f"{fmt}/{kind}" for fmt in FORMATS for kind in KINDS)
OUTCOMES = ("refused", "same", "cleaned", "warned", "crash", "hang", "other", "silent")
BAD_OUTCOMES = ("crash", "hang", "other", "silent")
_DEADLINE = 60.0  # [s] per case (a read takes well under 1 s)
BAD_FIELDS = ["nan", "inf", "", "abc", "1e999", "-2.7e154", "0x10", '"', "1,2", "\u0663", "\x00"]


def write_originals(folder: Path) -> dict[str, Path]:
    """The recorded log in every format: format -> its path (a file or a bag directory)."""
    import warnings

    import ndo_pin
    import ndo_pin.sim as sim
    from ndo_pin.logs import record

    run = sim.simulate(sim.FRICTION_PAYLOAD, duration=0.3)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        log = record(run, ndo_pin.load_model("arm3r"), rate=500.0, jitter=3e-4,
                     repeat_probability=0.05, velocity_noise=0.01, seed=5)  # fmt: skip
    paths = {
        "csv": folder / "log.csv",
        "parquet": folder / "log.parquet",
        "sqlite3": folder / "log_sqlite3",
        "mcap": folder / "log_mcap",
        "ros1": folder / "log.bag",
    }
    log.write_csv(paths["csv"])
    log.write_parquet(paths["parquet"])
    for fmt in ("sqlite3", "mcap", "ros1"):
        log.write_bag(paths[fmt], format=fmt)
    return paths


def _target(path: Path, rng: random.Random) -> Path:
    """The file of a case to damage: the file itself, or one file of a bag directory."""
    if path.is_file():
        return path
    files = sorted(p for p in path.iterdir() if p.is_file())
    storage = [p for p in files if p.name != "metadata.yaml"]
    return rng.choice(storage if rng.random() < 0.8 else files)


def _truncate(rng: random.Random, data: bytes) -> bytes:
    return data[: rng.randrange(len(data))]


def _bitflip(rng: random.Random, data: bytes) -> bytes:
    out = bytearray(data)
    for _ in range(rng.choice((1, 1, 1, 2, 3))):
        i = rng.randrange(len(out))
        out[i] ^= 1 << rng.randrange(8)
    return bytes(out)


def _mutate(rng: random.Random, data: bytes, text: bool) -> bytes:
    if text and rng.random() < 0.5:
        lines = data.decode().split("\n")
        i, j = rng.randrange(len(lines)), rng.randrange(len(lines))
        choice = rng.randrange(4)
        if choice == 0:
            lines[i], lines[j] = lines[j], lines[i]
        elif choice == 1:
            lines.insert(i, lines[j])
        elif choice == 2:
            fields = lines[i].split(",")
            fields[rng.randrange(len(fields))] = rng.choice(BAD_FIELDS)
            lines[i] = ",".join(fields)
        else:
            lines[i] = lines[i].replace(",", rng.choice((";", "", ",,")), 1)
        return "\n".join(lines).encode()
    start = rng.randrange(len(data))
    size = rng.choice((1, 4, 16, 256, 4096))
    choice = rng.randrange(4)
    if choice == 0:
        return data[:start] + data[start + size :]
    if choice == 1:
        return data[: start + size] + data[start : start + size] + data[start + size :]
    noise = rng.randbytes(size)
    if choice == 2:
        return data[:start] + noise + data[start + size :]
    return data[:start] + noise + data[start:]


def write_cases(folder: Path, per_category: int, seed: int) -> list[tuple[str, Path, Path]]:
    """(category, damaged copy, undamaged original) for each seeded case."""
    rng = random.Random(seed)
    (folder / "originals").mkdir()
    originals = write_originals(folder / "originals")
    cases = []
    for category in CATEGORIES:
        fmt, kind = category.split("/")
        for i in range(per_category):
            copy = folder / f"{fmt}_{kind}_{i}"
            copy.mkdir()
            copy = copy / originals[fmt].name
            if originals[fmt].is_dir():
                shutil.copytree(originals[fmt], copy)
            else:
                shutil.copy(originals[fmt], copy)
            target = _target(copy, rng)
            data = target.read_bytes()
            if kind == "truncate":
                damaged = _truncate(rng, data)
            elif kind == "bitflip":
                damaged = _bitflip(rng, data)
            else:
                damaged = _mutate(rng, data, text=fmt == "csv")
            target.write_bytes(damaged)
            cases.append((category, copy, originals[fmt]))
    return cases


WORKER = r"""
import json, sys, warnings
import numpy as np
import ndo_pin
from ndo_pin.logs import read_log

FIELDS = ("t", "q", "dq", "tau", "f_ext", "f_dis", "labels")
warnings.simplefilter("ignore")
references = {}

def same(a, b):
    if a.joint_names != b.joint_names or a.start_ns != b.start_ns:
        return False
    for name in FIELDS:
        x, y = getattr(a, name), getattr(b, name)
        if (x is None) != (y is None) or (x is not None and not np.array_equal(x, y)):
            return False
    return True

for line in open(sys.argv[1], encoding="utf-8"):
    index, path, original = line.rstrip("\n").split("\t")
    if original not in references:
        references[original] = read_log(original)
    reference = references[original]
    print(json.dumps({"start": int(index)}), flush=True)
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            log = read_log(path)
        edits = [str(w.message) for w in caught if w.category.__name__ == "LogEditWarning"]
        if same(log, reference):
            result = {"outcome": "same"}
        elif log.cleaning.dropped > reference.cleaning.dropped:
            result = {"outcome": "cleaned", "detail": log.cleaning.summary()}
        elif edits:
            result = {"outcome": "warned", "detail": edits[0][:300]}
        else:
            result = {"outcome": "silent", "detail": f"{len(log)} rows, {log.cleaning.summary()}"}
    except ndo_pin.NdoError as exc:
        result = {"outcome": "refused" if str(exc) else "other", "detail": str(exc)[:300]}
    except BaseException as exc:
        result = {"outcome": "other", "detail": f"{type(exc).__name__}: {exc}"[:300]}
    result["index"] = int(index)
    print(json.dumps(result), flush=True)
"""


def run_cases(cases: list[tuple[str, Path, Path]]) -> list[dict]:
    """Read every case in worker subprocesses; a crash or hang restarts the worker."""
    results = run_in_workers(
        len(cases), lambda i: (str(cases[i][1]), str(cases[i][2])), WORKER, (),
        cases[0][1].parent.parent, _DEADLINE,
    )  # fmt: skip
    return [{**results[i], "category": cases[i][0], "file": cases[i][1].parent.name}
            for i in sorted(results)]  # fmt: skip


def tally(results: list[dict]) -> dict[str, Counter]:
    return tally_by(results, CATEGORIES)


def table(counts: dict[str, Counter]) -> str:
    return table_of(counts, OUTCOMES, 8)


def fuzz(per_category: int, seed: int = 0) -> tuple[dict[str, Counter], list[dict]]:
    with tempfile.TemporaryDirectory(prefix="ndo-fuzz-logs-") as folder:
        results = run_cases(write_cases(Path(folder), per_category, seed))
    return tally(results), results


if __name__ == "__main__":
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 20
    counts, results = fuzz(n, int(sys.argv[2]) if len(sys.argv) > 2 else 0)
    print(table(counts))
    for result in results:
        if result["outcome"] in BAD_OUTCOMES:
            print(result)
