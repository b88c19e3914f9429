"""The live estimator's recorder: preallocated rows, written in place, oldest overwritten.

Every array is allocated once, for ``capacity`` rows; a control loop writes row
``count % capacity`` of each and then ``commit``s it, so recording never allocates, copies a
history or blocks. When more than ``capacity`` rows have been committed, each new row
overwrites the oldest one: the recorder then holds the last ``capacity`` rows, and
``dropped`` counts the ones lost (a 1 kHz loop must neither stop nor raise because its
history is long; size ``capacity`` for the run: 8·(1 + nq + 3·nv) bytes a row, 232 for a
7-joint arm, about 14 MB a minute at 1 kHz; docs/live.md).
"""

from __future__ import annotations

import numpy as np

from ndo_pin.checks import integer
from ndo_pin.errors import InvalidInputError

__all__ = ["RingRecorder"]


class RingRecorder:
    """Preallocated rows of a live run, in the order of a ``JointLog``.

    Args:
        capacity: rows kept (≥ 2: the observer reads the previous row while the new one is
            written).
        nq: positions per row; nv: velocities and torques per row.
        measured: also keep the measured velocity beside the one the observer used.
        timed: also keep each step's cost [ns].

    Attributes:
        t: time stamps [s], (capacity,).
        inputs: each row's q, measured q̇ and τ side by side, (capacity, nq + 2·nv).
        q: positions [rad or m], (capacity, nq) (a view of ``inputs``, as ``tau``).
        dq: the velocities the observer used [rad/s], (capacity, nv).
        tau: torques held from each row's stamp on [N·m], (capacity, nv).
        f_hat: the estimate at each row [N·m], (capacity, nv).
        dq_measured: the measured velocities [rad/s], (capacity, nv), or ``None``.
        cost_ns: each step's cost [ns], (capacity,) int64, or ``None``.
        count: rows committed since construction (not bounded by ``capacity``).
    """

    def __init__(
        self, capacity: int, nq: int, nv: int, *, measured: bool = False, timed: bool = False
    ) -> None:
        capacity = integer("capacity", capacity, low=2)
        if capacity * (1 + nq + 5 * nv) * 8 > 2**34:
            raise InvalidInputError(
                f"expected a capacity whose buffers fit in 16 GiB, got capacity = {capacity}"
                f" ({capacity * (1 + nq + 5 * nv) * 8 / 2**30:.1f} GiB for nq = {nq}, nv = {nv})"
            )
        self.capacity = capacity
        # np.zeros maps pages lazily; touching them here keeps page faults out of the loop.
        self.t = np.ones(capacity)
        # One row holds a sample's inputs side by side (q, the measured q̇, τ), so one dot
        # product checks them all for finiteness; q, dq and tau are views of its columns.
        self.inputs = np.ones((capacity, nq + 2 * nv))
        self.q = self.inputs[:, :nq]
        measured_dq, self.tau = self.inputs[:, nq : nq + nv], self.inputs[:, nq + nv :]
        self.dq = np.ones((capacity, nv)) if measured else measured_dq
        self.f_hat = np.ones((capacity, nv))
        self.dq_measured = measured_dq if measured else None
        self.cost_ns = np.ones(capacity, dtype=np.int64) if timed else None
        self.count = 0

    @property
    def size(self) -> int:
        """Rows held: min(count, capacity)."""
        return min(self.count, self.capacity)

    @property
    def dropped(self) -> int:
        """Rows overwritten because the recorder was full."""
        return max(0, self.count - self.capacity)

    def ordered(self, name: str) -> np.ndarray | None:
        """A copy of the held rows of array ``name``, oldest first (``None`` if not kept)."""
        array = getattr(self, name)
        if array is None:
            return None
        if self.count <= self.capacity:
            return array[: self.count].copy()
        split = self.count % self.capacity
        return np.concatenate([array[split:], array[:split]])
