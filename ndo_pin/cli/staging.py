"""Results written into a staging folder, then moved into ``--out`` all at once.

A command that writes several files makes them in a staging folder and calls
:func:`publish` when all are done: the files move into ``--out`` and the command's own
names that this run did not write are removed, so a reused ``--out`` never mixes two runs
(other files in it are left alone). Signals wait while files move (:func:`signals_held`).
"""

from __future__ import annotations

import contextlib
import shutil
import signal
from collections.abc import Iterable, Iterator
from pathlib import Path

__all__ = ["publish", "signals_held"]


@contextlib.contextmanager
def signals_held() -> Iterator[None]:
    """SIGINT and SIGTERM wait until the block is done, then arrive as usual (POSIX)."""
    if not hasattr(signal, "pthread_sigmask"):
        yield
        return
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT, signal.SIGTERM})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


def publish(staging: Path, out: Path, owned: Iterable[str]) -> list[str]:
    """Move every file of ``staging`` into ``out`` (created), remove the ``owned`` names this
    run did not write, and return the names written, sorted."""
    with signals_held():  # --out holds one run's files, never a mix of two
        out.mkdir(parents=True, exist_ok=True)
        names = sorted(p.name for p in staging.iterdir())
        for name in names:
            shutil.move(str(staging / name), str(out / name))  # a rename on one file system
        for name in sorted(set(owned) - set(names)):
            if (out / name).is_file() or (out / name).is_symlink():
                (out / name).unlink()
    return names
