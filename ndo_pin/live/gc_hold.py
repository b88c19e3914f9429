"""Holding Python's cyclic garbage collector off while a control loop runs.

A collection of the youngest generation is triggered by allocation counts, in whatever
thread allocates, and a full one walks every tracked object: milliseconds on a process with a
large heap, which is a missed cycle on a 1 kHz robot. During a run the collector is disabled
and everything alive at the start is frozen (``gc.freeze``: moved to a generation that is
never collected), so nothing the loop does can trigger a collection. Reference counting
still frees everything that is not in a cycle; cycles made during the run are collected after
it. The previous state is restored on exit, also when the run raises.
"""

from __future__ import annotations

import gc
import threading
from collections.abc import Iterator
from contextlib import contextmanager

__all__ = ["gc_held"]

_lock = threading.Lock()
_depth = 0
_was_enabled = True


@contextmanager
def gc_held(collect: bool = True) -> Iterator[None]:
    """Disable and freeze the garbage collector for the ``with`` block (nestable).

    Args:
        collect: run one full collection first, outside the loop, so the run starts with no
            pending garbage (once, by the outermost block).
    """
    global _depth, _was_enabled
    with _lock:
        if _depth == 0:
            _was_enabled = gc.isenabled()
            if collect:
                gc.collect()
            gc.freeze()
            gc.disable()
        _depth += 1
    try:
        yield
    finally:
        with _lock:
            _depth -= 1
            if _depth == 0:
                gc.unfreeze()
                if _was_enabled:
                    gc.enable()
