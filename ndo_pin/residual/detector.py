"""``ContactDetector``: contact events in a residual, one sample at a time, as a robot's loop needs.

Per sample (t, f̂), O(nv) work into preallocated arrays (no allocation between events): f̂
is smoothed (``smooth`` samples); tare μ and thresholds T are learned over the quiet window
(``ndo_pin.residual.thresholds``); while idle, one compiled call per sample compares and lets
μ follow slow drifts (``ndo_pin.residual.detector_step``); an event starts where some
|d_j| = |x_j − μ_j| > T_j and lasts while some |d_j| > h·T_j, or until the residual settles
on a new level, which becomes the tare (``ndo_pin.residual.open_event``). It is confirmed
(``STARTED``, ``on_start``) ``min_duration`` after its start, at its third sample at least
(``MIN_SAMPLES``); shorter ones are dropped. ``detect_contacts`` says what each step adds.
Isolation: the most distal joint whose |d_j|/T_j at the event's strongest sample exceeds 2
(``LEAST_RATIO``) and ``significance`` (half) of the largest ratio there. Each rule and
number, and the recorded logs behind them: docs/identification.md §6.

``update`` returns ``NOTHING``, ``STARTED`` or ``ENDED``. The callbacks ``on_start(start,
joint)`` and ``on_end(contact)`` run inside ``update``, i.e. in the control thread: they
must be quick (set a flag, put on a queue), never block, print or plot.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np
from numpy.typing import ArrayLike

from ndo_pin.checks import finite_number, finite_vector, integer
from ndo_pin.errors import InvalidInputError
from ndo_pin.residual.detector_settings import (
    AUTO,
    HOLD,
    HYSTERESIS,
    LEAST_RATIO,
    MIN_DURATION,
    RELEASE,
    SETTLE,
    SIGNIFICANCE,
    detector_settings,
)
from ndo_pin.residual.detector_step import (
    ABOVE,
    CALM,
    FILTER,
    KEEP,
    NON_FINITE,
    ROWS,
    START,
    as_sample,
    check_finite,
    compiled_quiet_step,
)
from ndo_pin.residual.event import Contact
from ndo_pin.residual.open_event import OpenEvent, within
from ndo_pin.residual.thresholds import FLOOR, QUIET, RELATIVE_FLOOR, K, QuietSpan

__all__ = ["ENDED", "NOTHING", "STARTED", "ContactDetector"]

NOTHING, STARTED, ENDED = 0, 1, 2
"""``update``'s codes: no change, an event confirmed at this sample, an event ended."""

_LEARN, _IDLE, _CANDIDATE, _EVENT = range(4)
_FLOAT64 = np.dtype(np.float64)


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
        smooth: the filter's time constant [samples]; ``None``: none; ``"auto"``: ``SMOOTH``
            when the window alone sets T, none with a ``threshold``.
        k: multiple of the quiet window's standard deviation (about its trend line).
        floor: least threshold [N·m]; relative_floor: least threshold per |tare|.
        hysteresis: h in (0, 1]: an event lasts while some |d_j| > h·T_j.
        settle: [s] the residual must hold one level to end an event by re-taring.
        release: the settled level must be below this fraction of the event's largest peak
            on every joint, in the first ``hold`` [s] of the event (after it, any settled
            level ends it: a touch held still longer is taken as a new offset).
        track: the idle tare's drift tracking's time constant [s]; ``None``: none;
            ``"auto"``: ``TRACK`` when the window alone sets T, none with a ``threshold``.
        min_duration: shorter events are dropped [s].
        significance: a joint counts for isolation if its |d_j|/T_j at the event's
            strongest sample exceeds 2 (``LEAST_RATIO``) and this fraction of the largest
            ratio there.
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
        smooth: float | str | None = AUTO,
        k: float = K,
        floor: float = FLOOR,
        relative_floor: float = RELATIVE_FLOOR,
        hysteresis: float = HYSTERESIS,
        settle: float = SETTLE,
        release: float = RELEASE,
        hold: float = HOLD,
        track: float | str | None = AUTO,
        min_duration: float = MIN_DURATION,
        significance: float = SIGNIFICANCE,
        joint_names: Sequence[str] | None = None,
        on_start: Callable[[float, int], None] | None = None,
        on_end: Callable[[Contact], None] | None = None,
    ) -> None:
        nv = integer("nv", nv, 1)
        self.nv, self._shape = nv, (nv,)
        settings = detector_settings(
            nv, quiet, quiet_samples, threshold, smooth, k, floor, relative_floor, hysteresis,
            settle, release, hold, track, min_duration, significance, joint_names, on_start,
            on_end,
        )  # fmt: skip
        (self._quiet, self._samples, self._given, self._k, self._floor, self._relative,
         self._smooth, self._alpha, self._h, self._settle, self._release, self._hold,
         self._rate, self._min, self._share, self._names, self._on_start,
         self._on_end) = settings  # fmt: skip
        self._span = QuietSpan(nv, self._quiet, self._samples)
        self._event = OpenEvent(nv)
        # preallocated state, written in place by update(): the compiled quiet step's rows
        self._work = np.zeros((len(ROWS), nv))
        self._quiet_step = compiled_quiet_step()
        self._x, self._tare, self._limit, self._low, self._d, self._a = self._work
        self._scratch = np.zeros(nv)
        self._above, self._finite = np.zeros(nv, bool), np.zeros(nv, bool)
        self._events: list[Contact] = []
        self.reset()
        if self._quiet is None and self._samples is None:
            self._limit[:] = self._given
            if tare is not None:
                self._tare[:] = finite_vector("tare", tare, nv)
            np.multiply(self._limit, self._h, out=self._low)
            self._state = _IDLE
        elif tare is not None:
            raise InvalidInputError("expected tare= only without quiet= (the window sets it)")

    def reset(self) -> None:
        """Forget every sample and event (the settings stay; a given threshold stays)."""
        self._span.reset()
        self._events.clear()
        self._state = _LEARN if (self._quiet or self._samples) else _IDLE
        self._t = -math.inf
        self._calm = math.nan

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
        if (
            f_hat.__class__ is not np.ndarray
            or f_hat.dtype is not _FLOAT64
            or f_hat.shape != self._shape
            or not f_hat.flags.c_contiguous
        ):
            f_hat = as_sample(f_hat, self._shape)
        dt, self._t = t - self._t, t
        raw, work, state = f_hat, self._work, self._state
        smoothed = self._smooth is not None
        mode = KEEP if not smoothed else (START if dt == math.inf else FILTER)
        # the tare's drift tracking, on a quiet idle sample
        gain = min(1.0, dt * self._rate) if self._rate and dt < math.inf else 0.0
        code = self._quiet_step(f_hat, work, mode, self._alpha, state == _IDLE, gain)
        if code == NON_FINITE:  # only with smoothing, before the filter keeps a NaN for ever
            check_finite(t, f_hat, self._finite)
        if code != ABOVE:
            return self._quiet_sample(code, t)
        if smoothed:
            f_hat = self._x
        else:  # without smoothing a NaN reaches here (it fails the threshold test)
            check_finite(t, f_hat, self._finite)
        event = self._event
        if state == _LEARN:
            if self._learn(t, f_hat):
                return NOTHING
            code = self._quiet_step(f_hat, work, KEEP, self._alpha, True, gain)  # now idle
            if code != ABOVE:
                return self._quiet_sample(code, t)
        if state in (_LEARN, _IDLE):
            self._state = _CANDIDATE
            event.begin(t, f_hat, self._d, self._a, self._limit, self._tare, self._calm)
        else:
            event.follow(t, self._d, self._a, self._limit)
        a, flags = self._a, self._above
        np.greater(a, self._low, out=flags)
        if not np.count_nonzero(flags) and (
            raw is f_hat or within(raw, self._tare, self._low, self._scratch, flags)
        ):
            return self._stop(event.last, False)
        if event.settled(t, f_hat, a, self._limit, self._low, self._settle, self._release,
                         self._hold, self._tare):  # fmt: skip
            return self._stop(event.last, True)
        event.last, event.samples = t, event.samples + 1
        if self._state == _CANDIDATE and event.lasts(t, self._min):
            self._state = _EVENT
            if self._on_start is not None:
                self._on_start(event.start, event.joint(self._least()))
            return STARTED
        return NOTHING

    def _quiet_sample(self, code: int, t: float) -> int:
        if code == CALM:
            self._calm = t
        return NOTHING

    def finish(self, t: float | None = None) -> int:
        """End an open event at the last sample (``t`` [s] is only checked, if given).

        Returns:
            ``ENDED`` if an event was open and long enough, else ``NOTHING``.
        """
        if t is not None:
            finite_number("t", t, "[s]")
        if self._state not in (_CANDIDATE, _EVENT):
            return NOTHING
        event = self._event
        if not event.lasts(event.last, self._min):
            self._state = _IDLE
            return NOTHING
        if self._state == _CANDIDATE and self._on_start is not None:  # confirmed only now
            self._on_start(event.start, event.joint(self._least()))
        return self._stop(event.last, False)

    def _learn(self, t: float, x: np.ndarray) -> bool:
        """Take a window sample; True while the window lasts (the sample is used up)."""
        over, used = self._span.take(t, x)
        if not over:
            return True
        levels = self._span.window.levels(self._k, self._floor, self._relative, self._given)
        self._tare[:], self._limit[:] = levels
        np.multiply(self._limit, self._h, out=self._low)
        self._state, self._calm = _IDLE, t
        return used  # the window's last sample is used up; a later one is detected

    def _least(self) -> float:
        """The ratio a joint must exceed at the strongest sample to count for isolation."""
        return max(LEAST_RATIO, self._share * self._event.best)

    def _stop(self, end: float, retared: bool) -> int:
        confirmed = self._state == _EVENT or self._event.lasts(end, self._min)
        self._state = _IDLE
        self._calm = self._t
        if not confirmed:
            return NOTHING
        contact = self._event.contact(end, retared, self._least(), self._names)
        self._events.append(contact)
        if self._on_end is not None:
            self._on_end(contact)
        return ENDED
