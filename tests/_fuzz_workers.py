"""The runner both fuzzers share: cases read in worker subprocesses, a crash or hang counted.

A worker is ``python -c WORKER *args LISTING``: it reads the work list (one case a line, its
index first, tab-separated fields after), prints ``{"start": i}`` before case i and the
case's result (JSON with ``"index"``) after it. When a worker dies, its case is a ``crash``
(killed by a signal) or ``other``; when it stays silent for ``deadline`` seconds, a
``hang``; either way a new worker takes the cases left.
"""

from __future__ import annotations

import json
import os
import selectors
import subprocess
import sys
import tempfile
from collections import Counter
from collections.abc import Callable, Sequence
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def run_in_workers(
    count: int,
    fields: Callable[[int], Sequence[str]],
    worker: str,
    args: Sequence[str],
    folder: Path,
    deadline: float,
) -> dict[int, dict]:
    """The result of each of ``count`` cases, by index (module docstring)."""
    results: dict[int, dict] = {}
    pending = list(range(count))
    env = {**os.environ, "PYTHONPATH": os.environ.get("NDO_FUZZ_TARGET", str(ROOT))}
    while pending:
        # The work list goes in a file: written to stdin it would fill the pipe while the
        # worker's answers fill the other one (a deadlock beyond ~64 kB).
        listing = folder / f"worklist_{pending[0]}.txt"
        listing.write_text(
            "".join("\t".join([str(i), *fields(i)]) + "\n" for i in pending), encoding="utf-8"
        )
        process = subprocess.Popen(
            [sys.executable, "-c", worker, *args, str(listing)],
            stdout=subprocess.PIPE,
            stderr=subprocess.DEVNULL,
            text=True,
            env=env,
            cwd=tempfile.gettempdir(),  # "-c" puts the cwd first on sys.path
        )
        current = None
        with selectors.DefaultSelector() as selector:
            selector.register(process.stdout, selectors.EVENT_READ)
            while True:
                if not selector.select(timeout=deadline):
                    process.kill()
                    results[current] = {"index": current, "outcome": "hang"}
                    break
                line = process.stdout.readline()
                if not line:
                    code = process.wait()
                    if current is None:  # the worker failed before the first case
                        raise RuntimeError(f"the fuzz worker exited with {code} before any case")
                    if current not in results:
                        outcome = "crash" if code < 0 else "other"
                        results[current] = {"index": current, "outcome": outcome, "code": code}
                    break
                message = json.loads(line)
                if "start" in message:
                    current = message["start"]
                else:
                    results[message["index"]] = message
        process.wait()
        pending = [i for i in pending if i not in results]
    return results


def tally(results: list[dict], categories: Sequence[str]) -> dict[str, Counter]:
    """Outcomes counted per category (every one of ``categories`` listed, in order)."""
    counts = {category: Counter() for category in categories}
    for result in results:
        counts.setdefault(result["category"], Counter())[result["outcome"]] += 1
    return counts


def table(counts: dict[str, Counter], outcomes: Sequence[str], width: int) -> str:
    """A text table: a row per category and one for all, a column per outcome and the total."""
    first = max(len("category"), *(len(c) for c in counts)) + 2

    def row(name: str, counter: Counter) -> str:
        cells = "".join(f"{counter[o]:>{width}}" for o in outcomes)
        return f"{name:<{first}}{cells}{sum(counter.values()):>{width}}"

    lines = [f"{'category':<{first}}" + "".join(f"{o:>{width}}" for o in (*outcomes, "total"))]
    lines += [row(category, counter) for category, counter in counts.items()]
    lines.append(row("all", sum(counts.values(), Counter())))
    return "\n".join(lines)
