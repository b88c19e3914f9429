"""``ContactDetector``: contact events in a residual, one sample at a time, as a robot's loop needs.

Per sample (t, f̂), O(nv) work into preallocated arrays (no allocation between events):

0. **Smooth**: x = f̂ through a first-order filter whose time constant is ``smooth``
   samples (1), x += (f̂ − x)·(1 − exp(−1/smooth)); everything below sees x. A momentum
   observer passes each sample's velocity noise to f̂ unfiltered (K·M·q̇: σ ≈ 0.1 N·m on a
   held Panda's shoulder and elbow at K = 45 with 1e-3 rad/s noise, so 6σ ≈ 0.7 N·m),
   while a touch reaches f̂ no faster than the observer's time constant 1/K (22 ms at
   K = 45, 4 rows of a 200 Hz log with its repeats dropped). One sample's filter takes the
   white noise's spread to √(a/(2 − a)) = 0.68 of it (a = 1 − e⁻¹) and delays a touch by
   about one sample; counted in samples, not seconds, it does so at any rate (1 ms in a
   1 kHz loop).
1. **Learn** (unless given ``threshold`` alone): over the quiet window the tare μ and the
   thresholds T (``ndo_pin.residual.thresholds``: mean, k·std, floors). Nothing is detected
   before the window ends; samples before its start are ignored.
2. **Idle**: d = f̂ − μ. An event starts at the first sample where some |d_j| > T_j. While
   idle, μ follows slow drifts (``track``: a first-order filter of time constant 0.25 s), so
   a stiction offset creeping back after a touch raises no alarm of its own; a touch's rise
   (tens of ms) is much faster.
3. **Event**: per joint the peak of d_j; the event lasts while some |d_j| > h·T_j
   (hysteresis h relative to each joint's threshold), or the same holds for the unsmoothed
   f̂ (x lags a jump: crossing the band on its way to a new level is no end). It also ends
   once the residual has *settled*: every joint within ±T_j of one level for ``settle``
   (0.25 s), there below ``release`` (half) the event's largest peak, or at any level once
   the event is ``hold`` (1 s) old. Joint friction at standstill leaves offsets after a
   touch (0.5–0.8 N·m on a held Panda, issue 17) that never fall back under h·T_j; the
   settled level becomes the new tare (re-taring), so the next touch is a new event. A push
   held at its peak for less than ``hold`` is never re-tared away; one held longer ends
   there, and its release is a new event.
4. Events shorter than ``min_duration`` are dropped: an event is *confirmed* (``STARTED`` is
   returned, ``on_start`` called) at the first sample ``min_duration`` after its start.

Isolation: the most distal joint whose |d_j|/T_j, at the event's strongest sample, exceeds 1
and ``significance`` (half) of the largest ratio there (``ndo_pin.residual.contacts``): the
arm swings as a touch comes and goes, and the joints beyond the touched link, held by their
friction, take up part of it (up to 45 % of the strongest ratio in the tuning logs).

``update`` returns ``NOTHING``, ``STARTED`` or ``ENDED``. The callbacks ``on_start(start,
joint)`` and ``on_end(contact)`` run inside ``update``, i.e. in the control thread: they
must be quick (set a flag, put on a queue), never block, print or plot.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np
from numpy.typing import ArrayLike

from ndo_pin.checks import finite_number, finite_vector, integer, positive_vector
from ndo_pin.errors import InvalidInputError
from ndo_pin.residual.detector_step import (
    ABOVE,
    CALM,
    FILTER,
    KEEP,
    NON_FINITE,
    ROWS,
    START,
    compiled_quiet_step,
)
from ndo_pin.residual.event import Contact
from ndo_pin.residual.thresholds import FLOOR, QUIET, RELATIVE_FLOOR, SMOOTH, K, QuietWindow

__all__ = ["ENDED", "NOTHING", "STARTED", "ContactDetector"]

NOTHING, STARTED, ENDED = 0, 1, 2
"""``update``'s codes: no change, an event confirmed at this sample, an event ended."""

HYSTERESIS, SETTLE, RELEASE, HOLD, TRACK = 0.5, 0.25, 0.25, 1.0, 0.25
MIN_DURATION, SIGNIFICANCE, LEAST_RATIO = 0.005, 0.5, 2.0
_LEARN, _IDLE, _CANDIDATE, _EVENT = range(4)
_FLOAT64 = np.dtype(np.float64)


def _window(quiet: object) -> tuple[float, float, bool]:
    """(t0, t1, relative): a duration from the first sample, or an absolute (t0, t1)."""
    if isinstance(quiet, tuple | list):
        if len(quiet) != 2:
            raise InvalidInputError(f"expected quiet as (t0, t1) [s], got {quiet!r}")
        t0, t1 = (finite_number(f"quiet[{i}]", v, "[s]") for i, v in enumerate(quiet))
        if t1 <= t0:
            raise InvalidInputError(f"expected quiet (t0, t1) with t0 < t1 [s], got {quiet!r}")
        return t0, t1, False
    if isinstance(quiet, bool) or not isinstance(quiet, int | float | np.floating | np.integer):
        raise InvalidInputError(
            f"expected quiet as a duration [s] or (t0, t1) [s], got {quiet!r:.80}"
        )
    duration = finite_number("quiet", quiet, "[s]")
    if duration <= 0:
        raise InvalidInputError(f"expected a quiet duration > 0 [s], got {quiet!r}")
    return 0.0, duration, True


class ContactDetector:
    """Contact events in a residual, fed one sample at a time (module docstring).

    Args:
        nv: joints (the length of each f̂).
        quiet: the contact-free window that sets tare and thresholds: a duration [s] from
            the first sample, or (t0, t1) [s]; ``None`` to use ``threshold`` (and ``tare``)
            as given.
        quiet_samples: instead of a duration, the first ``quiet_samples`` samples.
        threshold: T per joint [N·m], a number or (nv,): the thresholds if ``quiet`` is
            None, else a floor under the learned ones.
        tare: μ per joint [N·m] when ``quiet`` is None (zeros if omitted).
        smooth: time constant of the filter on f̂ [samples] (module docstring); ``None``
            for none.
        k: multiple of the quiet window's standard deviation (about its trend line).
        floor: least threshold [N·m]; relative_floor: least threshold per |tare|.
        hysteresis: h in (0, 1]: an event lasts while some |d_j| > h·T_j.
        settle: [s] the residual must hold one level to end an event by re-taring.
        release: the settled level must be below this fraction of the event's largest peak
            on every joint, in the first ``hold`` [s] of the event (after it, any settled
            level ends it: a touch held still longer is taken as a new offset).
        track: time constant [s] of the idle tare's drift tracking; ``None`` for none.
        min_duration: shorter events are dropped [s].
        significance: a joint counts for isolation if its |d_j|/T_j at the event's
            strongest sample exceeds 1 and this fraction of the largest ratio there.
        joint_names: names for ``Contact.joint_name`` (else joint_1 … joint_nv).
        on_start: called as ``on_start(start [s], joint)`` when an event is confirmed.
        on_end: called as ``on_end(contact)`` when an event ends.

    Raises:
        InvalidInputError: bad settings (each message names its argument).
    """

    def __init__(
        self,
        nv: int,
        *,
        quiet: float | tuple[float, float] | None = QUIET,
        quiet_samples: int | None = None,
        threshold: float | ArrayLike | None = None,
        tare: ArrayLike | None = None,
        smooth: float | None = SMOOTH,
        k: float = K,
        floor: float = FLOOR,
        relative_floor: float = RELATIVE_FLOOR,
        hysteresis: float = HYSTERESIS,
        settle: float = SETTLE,
        release: float = RELEASE,
        hold: float = HOLD,
        track: float | None = TRACK,
        min_duration: float = MIN_DURATION,
        significance: float = SIGNIFICANCE,
        joint_names: Sequence[str] | None = None,
        on_start: Callable[[float, int], None] | None = None,
        on_end: Callable[[Contact], None] | None = None,
    ) -> None:
        nv = integer("nv", nv, 1)
        self.nv, self._shape = nv, (nv,)
        if quiet_samples is not None:
            self._samples, quiet = integer("quiet_samples", quiet_samples, 2), None
        else:
            self._samples = None
        if quiet is None and self._samples is None and threshold is None:
            raise InvalidInputError("expected quiet= or quiet_samples= or threshold=")
        self._quiet = None if quiet is None else _window(quiet)
        self._given = None if threshold is None else positive_vector("threshold", threshold, nv)
        self._k = self._positive("k", k)
        self._smooth = None if smooth is None else self._positive("smooth", smooth)
        self._alpha = 0.0 if smooth is None else 1.0 - math.exp(-1.0 / self._smooth)
        self._floor = self._positive("floor", floor, zero=True)
        self._relative = self._positive("relative_floor", relative_floor, zero=True)
        self._h = self._positive("hysteresis", hysteresis)
        if self._h > 1.0:
            raise InvalidInputError(f"expected hysteresis in (0, 1], got {hysteresis!r}")
        self._settle = self._positive("settle", settle, unit="[s]")
        self._release = self._positive("release", release)
        self._hold = self._positive("hold", hold, unit="[s]")
        self._track = None if track is None else self._positive("track", track, unit="[s]")
        self._rate = 0.0 if track is None else 1.0 / self._track
        self._min = self._positive("min_duration", min_duration, zero=True, unit="[s]")
        self._share = self._positive("significance", significance, zero=True)
        if self._share >= 1.0:
            raise InvalidInputError(f"expected significance in [0, 1), got {significance!r}")
        if joint_names is None:
            joint_names = tuple(f"joint_{j + 1}" for j in range(nv))
        if isinstance(joint_names, str) or len(joint_names) != nv:
            raise InvalidInputError(f"expected joint_names as {nv} names, got {joint_names!r:.120}")
        self._names = tuple(str(n) for n in joint_names)
        self._on_start, self._on_end = on_start, on_end
        for name, fn in (("on_start", on_start), ("on_end", on_end)):
            if fn is not None and not callable(fn):
                raise InvalidInputError(f"expected {name} callable, got {type(fn).__name__}")
        self._window = QuietWindow(nv)
        self._steady = QuietWindow(nv)
        # preallocated state, written in place by update()
        # the compiled quiet step's rows (detector_step.ROWS), then the event's own state
        self._work = np.zeros((len(ROWS), nv))
        self._quiet_step = compiled_quiet_step()
        for writeable in (True, False):  # load both kinds now, not at a live loop's first f̂
            sample = np.zeros(nv)
            sample.flags.writeable = writeable
            self._quiet_step(sample, np.zeros((len(ROWS), nv)), KEEP, 0.5, True, 0.5)
        self._x, self._tare, self._limit, self._low, self._d, self._a = self._work
        (self._peak, self._peak_abs, self._anchor, self._event_tare, self._scratch,
         self._at_best) = (np.zeros(nv) for _ in range(6))  # fmt: skip
        self._above = np.zeros(nv, bool)
        self._finite = np.zeros(nv, bool)
        self._events: list[Contact] = []
        self.reset()
        if quiet is None and self._samples is None:
            self._limit[:] = self._given
            if tare is not None:
                self._tare[:] = finite_vector("tare", tare, nv)
            np.multiply(self._limit, self._h, out=self._low)
            self._state = _IDLE
        elif tare is not None:
            raise InvalidInputError("expected tare= only without quiet= (the window sets it)")

    @staticmethod
    def _positive(name: str, value: object, zero: bool = False, unit: str = "") -> float:
        number = finite_number(name, value, unit)
        if number < 0 or (number == 0 and not zero):
            relation = ">=" if zero else ">"
            raise InvalidInputError(
                f"expected {name} {relation} 0{' ' + unit if unit else ''}, got {value!r}"
            )
        return number

    def reset(self) -> None:
        """Forget every sample and event (the settings stay; a given threshold stays)."""
        self._window.reset()
        self._steady.reset()
        self._events.clear()
        self._state = _LEARN if (self._quiet or self._samples) else _IDLE
        self._first = math.nan
        self._t = -math.inf
        self._calm = math.nan
        self._start = math.nan

    # -- results -------------------------------------------------------------------------
    @property
    def ready(self) -> bool:
        """Whether tare and thresholds are known (the quiet window is over)."""
        return self._state != _LEARN

    @property
    def active(self) -> bool:
        """Whether an event is confirmed and not yet ended."""
        return self._state == _EVENT

    @property
    def thresholds(self) -> np.ndarray:
        """T per joint [N·m], (nv,) (a copy; zeros before the window ends)."""
        return self._limit.copy()

    @property
    def tare(self) -> np.ndarray:
        """The current tare μ per joint [N·m], (nv,) (a copy)."""
        return self._tare.copy()

    @property
    def events(self) -> tuple[Contact, ...]:
        """The ended events, in time order."""
        return tuple(self._events)

    # -- the loop ------------------------------------------------------------------------
    def update(self, t: float, f_hat: np.ndarray) -> int:
        """Take one sample: t [s] (increasing), f̂ [N·m] (nv,) float array.

        Returns:
            ``STARTED`` if an event is confirmed at this sample, ``ENDED`` if one ended,
            else ``NOTHING``.

        Raises:
            InvalidInputError: t not after the previous sample, f̂ of another shape, a
                non-finite f̂, or a quiet window with fewer than 10 samples.
        """
        if not t > self._t:
            raise InvalidInputError(f"expected increasing t [s], got {t!r} after {self._t!r}")
        if f_hat.__class__ is not np.ndarray or f_hat.shape != self._shape:
            raise InvalidInputError(
                f"expected f_hat as a float array of shape ({self.nv},), got"
                f" {type(f_hat).__name__} of shape {np.shape(f_hat)}"
            )
        if f_hat.dtype is not _FLOAT64 or not f_hat.flags.c_contiguous:
            if f_hat.dtype.kind not in "fiu":
                raise InvalidInputError(f"expected f_hat as a real array, got dtype {f_hat.dtype}")
            f_hat = np.ascontiguousarray(f_hat, dtype=np.float64)
        dt, self._t = t - self._t, t
        raw, work, state = f_hat, self._work, self._state
        smoothed = self._smooth is not None
        mode = KEEP if not smoothed else (START if dt == math.inf else FILTER)
        # the tare's drift tracking, on a quiet idle sample
        gain = min(1.0, dt * self._rate) if self._rate and dt < math.inf else 0.0
        code = self._quiet_step(f_hat, work, mode, self._alpha, state == _IDLE, gain)
        if code == NON_FINITE:  # only with smoothing, before the filter keeps a NaN for ever
            self._check(t, f_hat)
        if code != ABOVE:
            if code == CALM:
                self._calm = t
            return NOTHING
        if smoothed:
            f_hat = self._x
        else:  # without smoothing a NaN reaches here (it fails the threshold test)
            self._check(t, f_hat)
        if state == _LEARN:
            if self._learn(t, f_hat):
                return NOTHING
            code = self._quiet_step(f_hat, work, KEEP, self._alpha, True, gain)  # now idle
            if code != ABOVE:
                if code == CALM:
                    self._calm = t
                return NOTHING
            self._begin(t, f_hat)
        elif state == _IDLE:
            self._begin(t, f_hat)
        else:
            self._follow(t)
        a, flags = self._a, self._above
        np.greater(a, self._low, out=flags)
        if not np.count_nonzero(flags) and (raw is f_hat or self._below(raw)):
            return self._stop(self._last, False)
        if self._settled(t, f_hat):
            return self._stop(self._last, True)
        self._last = t
        if self._state == _CANDIDATE and t - self._start >= self._min:
            self._state = _EVENT
            if self._on_start is not None:
                self._on_start(self._start, self._joint())
            return STARTED
        return NOTHING

    def _below(self, raw: np.ndarray) -> bool:
        """Whether the unsmoothed |f̂ − μ| is at most h·T on every joint."""
        np.subtract(raw, self._tare, out=self._scratch)
        np.abs(self._scratch, out=self._scratch)
        np.less_equal(self._scratch, self._low, out=self._above)
        return np.count_nonzero(self._above) == self.nv

    def _check(self, t: float, f_hat: np.ndarray) -> None:
        np.isfinite(f_hat, out=self._finite)
        if not self._finite.all():
            raise InvalidInputError(f"expected finite f_hat at t = {t!r} s, got {f_hat.tolist()}")

    def finish(self, t: float | None = None) -> int:
        """End an open event at the last sample (``t`` [s] is only checked, if given).

        Returns:
            ``ENDED`` if an event was open and long enough, else ``NOTHING``.
        """
        if t is not None:
            finite_number("t", t, "[s]")
        if self._state not in (_CANDIDATE, _EVENT):
            return NOTHING
        if self._last - self._start < self._min:
            self._state = _IDLE
            return NOTHING
        if self._state == _CANDIDATE and self._on_start is not None:  # confirmed only now
            self._on_start(self._start, self._joint())
        return self._stop(self._last, False)

    # -- the states ----------------------------------------------------------------------
    def _learn(self, t: float, x: np.ndarray) -> bool:
        """Take a window sample; True while the window lasts (the sample is used up)."""
        if math.isnan(self._first):
            self._first = t
        if self._samples is not None:
            inside, after = self._window.count < self._samples, False
        else:
            t0, t1, relative = self._quiet
            if relative:
                t0, t1 = t0 + self._first, t1 + self._first
            inside, after = t0 <= t <= t1, t > t1
        if inside:
            self._window.add(t, x)
            if self._samples is None or self._window.count < self._samples:
                return True
            after = True
        if not after:
            return True
        tare, limit = self._window.levels(self._k, self._floor, self._relative, self._given)
        self._tare[:], self._limit[:] = tare, limit
        np.multiply(self._limit, self._h, out=self._low)
        self._state, self._calm = _IDLE, t
        return inside  # the window's last sample is used up; a later one is detected

    def _begin(self, t: float, x: np.ndarray) -> None:
        self._state, self._start, self._last = _CANDIDATE, t, t
        self._onset = self._calm
        self._event_tare[:] = self._tare
        self._peak[:] = self._d
        self._peak_abs[:] = self._a
        np.divide(self._a, self._limit, out=self._scratch)
        self._best, self._best_t = float(self._scratch.max()), t
        self._at_best[:] = self._scratch
        self._anchor[:] = x
        self._steady.reset()
        self._steady.add(t, x)
        self._since = t

    def _follow(self, t: float) -> None:
        a = self._a
        np.greater(a, self._peak_abs, out=self._above)
        np.copyto(self._peak_abs, a, where=self._above)
        np.copyto(self._peak, self._d, where=self._above)
        np.divide(a, self._limit, out=self._scratch)
        ratio = float(self._scratch.max())
        if ratio > self._best:
            self._best, self._best_t = ratio, t
            self._at_best[:] = self._scratch

    def _settled(self, t: float, x: np.ndarray) -> bool:
        """Whether the residual has held one level for ``settle`` s, below ``release``·peak."""
        if t == self._start:
            return False
        np.subtract(x, self._anchor, out=self._scratch)
        np.abs(self._scratch, out=self._scratch)
        np.greater(self._scratch, self._limit, out=self._above)
        if self._above.any():  # moved: a new level starts here
            self._anchor[:] = x
            self._steady.reset()
            self._steady.add(t, x)
            self._since = t
            return False
        self._steady.add(t, x)
        if t - self._since < self._settle:
            return False
        if t - self._start < self._hold:
            np.maximum(self._low, self._release * float(self._peak_abs.max()), out=self._scratch)
            np.greater(self._a, self._scratch, out=self._above)
            if self._above.any():
                return False
        self._steady.mean(self._tare)  # re-tare on the settled level
        self._last = self._since
        return True

    def _significant(self) -> np.ndarray:
        # |d| at the event's strongest sample, not each joint's own peak: the arm's swing as
        # a touch comes and goes, and the offsets it leaves, load the joints beyond too
        np.greater(self._at_best, max(LEAST_RATIO, self._share * self._best), out=self._above)
        return self._above

    def _joint(self) -> int:
        significant = np.flatnonzero(self._significant())
        if len(significant):
            return int(significant[-1])
        # no joint stands out: the weakest claim that is always true, the first joint above
        # its threshold (a contact on any link loads the joints before it)
        return int(np.argmax(self._at_best > 1.0))

    def _stop(self, end: float, retared: bool) -> int:
        confirmed = self._state == _EVENT or (
            self._state == _CANDIDATE and end - self._start >= self._min
        )
        self._state = _IDLE
        self._calm = self._t
        if not confirmed:
            return NOTHING
        joint = self._joint()
        contact = Contact(
            start=self._start,
            end=end,
            peak_time=self._best_t,
            peak=self._peak.copy(),
            significant=tuple(bool(s) for s in self._significant()),
            joint=joint,
            joint_name=self._names[joint],
            wrench=None,
            onset=self._onset,
            tare=self._event_tare.copy(),
            retared=retared,
        )
        self._events.append(contact)
        if self._on_end is not None:
            self._on_end(contact)
        return ENDED
