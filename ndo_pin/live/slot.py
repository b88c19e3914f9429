"""A one-sample mailbox between a control loop and a viewer process: a seqlock in shared memory.

The control loop puts its latest (t, q, f̂) in the slot at every cycle
(:meth:`SharedSlot.publish`); a viewer in another process takes it whenever it is ready to draw
(:meth:`SharedSlot.read`). Neither ever waits for the other:

* the writer bumps a sequence number to an odd value, copies the sample into preallocated
  views of the shared array, and bumps it to the next even value; it allocates nothing (the
  counter is a Python float, taken from CPython's float free list; ``np.copyto`` into a view
  creates no object), holds no lock and makes no system call;
* the reader copies the sample and accepts it only if the sequence number was even and
  unchanged across the copy, else it tries again (a torn read is never returned).

The array lives in a file under ``/dev/shm`` (a temporary folder where there is none), mapped
by both processes. The stores are plain: their order is kept by x86-64's total store order,
on which this is tested; weaker memory models (ARM) would need barriers.

Layout (float64): ``[seq, t, q (nq), f̂ (nv), frames, first, last, drawn_seq]``; the last four
are the viewer's own counters (:meth:`record_frame`), read by the owner in :meth:`frames`.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import NamedTuple

import numpy as np

from ndo_pin.errors import InvalidInputError

__all__ = ["FrameCounters", "Sample", "SharedSlot"]

_HEADER = 2  # seq, t
_COUNTERS = 4  # frames, first, last, drawn_seq
_RETRIES = 1000  # a reader retries this often before reporting "no consistent sample yet"


class Sample(NamedTuple):
    """One consistent sample read from the slot.

    Attributes:
        seq: how many samples had been published when it was (1 for the first) [–].
        t: its time [s] (the publisher's clock).
        q: configuration [rad] (nq,) (a copy).
        f_hat: disturbance estimate [N·m] (nv,) (a copy).
    """

    seq: int
    t: float
    q: np.ndarray
    f_hat: np.ndarray


class FrameCounters(NamedTuple):
    """What the viewer counted (written by :meth:`SharedSlot.record_frame`).

    Attributes:
        frames: scene updates drawn, each from a new sample [–].
        first: time of the first [s] (``time.monotonic`` of the viewer: system-wide on Linux).
        last: time of the latest [s].
        drawn_seq: the sample number drawn last [–].
    """

    frames: int
    first: float
    last: float
    drawn_seq: int

    @property
    def rate_hz(self) -> float:
        """(frames − 1) / (last − first) [Hz]; 0 with fewer than two frames."""
        span = self.last - self.first
        return (self.frames - 1) / span if self.frames > 1 and span > 0.0 else 0.0


def _shared_folder() -> str | None:
    return "/dev/shm" if os.path.isdir("/dev/shm") and os.access("/dev/shm", os.W_OK) else None


class SharedSlot:
    """A (t, q, f̂) slot in a shared file, for one writer and one reader.

    Args:
        nq: configuration size.
        nv: estimate size.
        path: an existing slot file to attach to (the reader's side); None creates a new one,
            owned (and deleted by :meth:`close`) by this object.

    Raises:
        InvalidInputError: sizes that are not positive integers, or a file of another size.
    """

    def __init__(self, nq: int, nv: int, path: str | os.PathLike | None = None) -> None:
        for name, value in (("nq", nq), ("nv", nv)):
            if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 1:
                raise InvalidInputError(f"expected {name} as an integer >= 1, got {value!r}")
        self.nq, self.nv = int(nq), int(nv)
        size = _HEADER + self.nq + self.nv + _COUNTERS
        self.owner = path is None
        if self.owner:
            handle, name = tempfile.mkstemp(prefix="ndo-live-slot-", dir=_shared_folder())
            os.ftruncate(handle, size * 8)
            os.close(handle)
            path = name
        self.path = Path(path)
        if not self.path.is_file() or self.path.stat().st_size != size * 8:
            raise InvalidInputError(
                f"expected a slot file of {size * 8} bytes for nq = {nq}, nv = {nv},"
                f" got {str(self.path)!r}"
            )
        self._array = np.memmap(self.path, dtype=np.float64, mode="r+", shape=(size,))
        a = self._array
        # Views made once: indexing in publish() would create a new array object per call.
        self._q = a[_HEADER : _HEADER + self.nq]
        self._f = a[_HEADER + self.nq : _HEADER + self.nq + self.nv]
        self._counters = a[size - _COUNTERS :]
        self._seq = 2.0 * float(a[0] // 2)  # even: a writer starts from a consistent state
        self._frames = 0.0

    # -- writer (the control loop) -------------------------------------------------------
    def publish(self, t: float, q: np.ndarray, f_hat: np.ndarray) -> None:
        """Put the latest sample in the slot. Allocation-free for float64 (nq,) / (nv,) arrays.

        Args:
            t: its time [s].
            q: configuration [rad] (nq,).
            f_hat: disturbance estimate [N·m] (nv,).

        Raises:
            InvalidInputError: arrays that do not fit (nq,) and (nv,).
        """
        a = self._array
        self._seq += 1.0
        a[0] = self._seq  # odd: a write is in progress
        try:
            np.copyto(self._q, q)
            np.copyto(self._f, f_hat)
        except ValueError:
            raise InvalidInputError(
                f"expected q ({self.nq},) and f_hat ({self.nv},), got shapes {np.shape(q)} and"
                f" {np.shape(f_hat)}"
            ) from None
        finally:
            a[1] = t
            self._seq += 1.0
            a[0] = self._seq  # even: consistent again

    # -- reader (the viewer) ---------------------------------------------------------------
    def read(self) -> Sample | None:
        """The latest consistent sample; None if none was published yet (or the writer kept
        the slot busy for every one of 1000 tries)."""
        a = self._array
        for _ in range(_RETRIES):
            before = float(a[0])
            if before % 2.0:
                continue
            t, q, f_hat = float(a[1]), np.array(self._q), np.array(self._f)
            if float(a[0]) == before:
                return None if before == 0.0 else Sample(int(before) // 2, t, q, f_hat)
        return None

    def record_frame(self, now: float, seq: int) -> None:
        """Count one scene update drawn at ``now`` [s] from sample ``seq`` (the viewer's side)."""
        c = self._counters
        self._frames += 1.0
        if self._frames == 1.0:
            c[1] = now
        c[2], c[3] = now, float(seq)
        c[0] = self._frames

    def frames(self) -> FrameCounters:
        """The viewer's counters as last written."""
        c = self._counters
        return FrameCounters(int(c[0]), float(c[1]), float(c[2]), int(c[3]))

    @property
    def published(self) -> int:
        """How many samples were published so far [–]."""
        return int(self._array[0]) // 2

    def close(self) -> None:
        """Drop the mapping (unmapped once no sample copy refers to it); the owner also deletes
        the file. Idempotent; the slot cannot be used afterwards."""
        self._array = self._q = self._f = self._counters = None
        if self.owner:
            self.path.unlink(missing_ok=True)
