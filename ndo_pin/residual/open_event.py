"""The event a ``ContactDetector`` is following: its peaks, its strongest sample, its settling.

One preallocated object per detector, written in place from an event's first sample to its
end (``ndo_pin.residual.detector`` says when each method runs). Arrays are (nv,): d = x − μ
and a = |d| [N·m] of the sample, T the thresholds [N·m], h·T the hysteresis band.
"""

from __future__ import annotations

import math

import numpy as np

from ndo_pin.residual.detector_settings import MIN_SAMPLES
from ndo_pin.residual.event import Contact
from ndo_pin.residual.thresholds import QuietWindow

__all__ = ["OpenEvent", "within"]


def within(raw, tare, low, scratch, flags) -> bool:
    """Whether the unsmoothed |f̂ − μ| is at most h·T (``low``) on every joint (``scratch``
    and the bool ``flags`` are preallocated (nv,) arrays, written)."""
    np.subtract(raw, tare, out=scratch)
    np.abs(scratch, out=scratch)
    np.less_equal(scratch, low, out=flags)
    return np.count_nonzero(flags) == len(flags)


class OpenEvent:
    """The state of one event (module docstring).

    Attributes:
        start: the first sample above a threshold [s]; last: the event's last sample [s].
        onset: the last calm sample before it [s]; best: the largest |d_j|/T_j so far.
        samples: the samples taken into the event so far (the detector counts them).
    """

    def __init__(self, nv: int) -> None:
        (self._tare, self._peak, self._peak_abs, self._at_best, self._anchor,
         self._scratch) = (np.zeros(nv) for _ in range(6))  # fmt: skip
        self._above = np.zeros(nv, bool)
        self._steady = QuietWindow(nv)
        self.start = self.last = self.onset = self.best = self._best_t = self._since = math.nan
        self.samples = 0

    def begin(self, t: float, x, d, a, limit, tare, onset: float) -> None:
        """The event's first sample: x the smoothed f̂, μ the tare before it."""
        self.start = self.last = self._since = t
        self.onset, self.samples = onset, 0
        self._tare[:] = tare
        self._peak[:] = d
        self._peak_abs[:] = a
        np.divide(a, limit, out=self._scratch)
        self.best, self._best_t = float(self._scratch.max()), t
        self._at_best[:] = self._scratch
        self._anchor[:] = x
        self._steady.reset()
        self._steady.add(t, x)

    def follow(self, t: float, d, a, limit) -> None:
        """A later sample: each joint's peak of d, and the strongest sample (largest ratio)."""
        np.greater(a, self._peak_abs, out=self._above)
        np.copyto(self._peak_abs, a, where=self._above)
        np.copyto(self._peak, d, where=self._above)
        np.divide(a, limit, out=self._scratch)
        ratio = float(self._scratch.max())
        if ratio > self.best:
            self.best, self._best_t = ratio, t
            self._at_best[:] = self._scratch

    def settled(
        self, t: float, x, a, limit, low, settle: float, release: float, hold: float, tare
    ) -> bool:
        """Whether the residual has held one level (within ±T) for ``settle`` [s], below
        ``release``·peak while the event is younger than ``hold`` [s]; if so the settled
        level's mean is written into ``tare`` (re-taring) and ``last`` is where it began."""
        if t == self.start:
            return False
        np.subtract(x, self._anchor, out=self._scratch)
        np.abs(self._scratch, out=self._scratch)
        np.greater(self._scratch, limit, out=self._above)
        if self._above.any():  # moved: a new level starts here
            self._anchor[:] = x
            self._steady.reset()
            self._steady.add(t, x)
            self._since = t
            return False
        self._steady.add(t, x)
        if t - self._since < settle:
            return False
        if t - self.start < hold:
            np.maximum(low, release * float(self._peak_abs.max()), out=self._scratch)
            np.greater(a, self._scratch, out=self._above)
            if self._above.any():
                return False
        self._steady.mean(tare)
        self.last = self._since
        return True

    def lasts(self, end: float, min_duration: float) -> bool:
        """Whether the event, ending at ``end`` [s], lasts ``min_duration`` [s] and holds
        ``MIN_SAMPLES`` samples."""
        return end - self.start >= min_duration and self.samples >= MIN_SAMPLES

    def significant(self, least: float) -> np.ndarray:
        """The joints whose ratio at the strongest sample exceeds ``least`` (bool, (nv,))."""
        # |d| at the event's strongest sample, not each joint's own peak: the arm's swing as
        # a touch comes and goes, and the offsets it leaves, load the joints beyond too
        np.greater(self._at_best, least, out=self._above)
        return self._above

    def joint(self, least: float) -> int:
        """The isolated joint: the most distal significant one."""
        significant = np.flatnonzero(self.significant(least))
        if len(significant):
            return int(significant[-1])
        # no joint stands out: the weakest claim that is always true, the first joint above
        # its threshold (a contact on any link loads the joints before it)
        return int(np.argmax(self._at_best > 1.0))

    def contact(self, end: float, retared: bool, least: float, names: tuple[str, ...]):
        """The ended event as a ``Contact``."""
        joint = self.joint(least)
        return Contact(
            start=self.start,
            end=end,
            peak_time=self._best_t,
            peak=self._peak.copy(),
            significant=tuple(bool(s) for s in self.significant(least)),
            joint=joint,
            joint_name=names[joint],
            wrench=None,
            onset=self.onset,
            tare=self._tare.copy(),
            retared=retared,
        )
