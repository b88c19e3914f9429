"""``ContactDetector``'s settings, checked once: what each argument may be, and its defaults.

The detector (``ndo_pin.residual.detector``) takes them as keyword arguments and keeps the
checked values; what each one does is in its docstring. Every message names the argument.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from ndo_pin.checks import finite_number, integer, positive_vector
from ndo_pin.errors import InvalidInputError
from ndo_pin.residual.thresholds import SMOOTH

__all__ = [
    "AUTO",
    "HOLD",
    "HYSTERESIS",
    "LEAST_RATIO",
    "MIN_DURATION",
    "MIN_SAMPLES",
    "RELEASE",
    "SETTLE",
    "SIGNIFICANCE",
    "TRACK",
    "DetectorSettings",
    "detector_settings",
]

HYSTERESIS, SETTLE, RELEASE, HOLD, TRACK = 0.5, 0.25, 0.25, 1.0, 0.25
"""Defaults: h (of T), settle [s], release (of the peak), hold [s], track [s]."""
MIN_DURATION, SIGNIFICANCE, LEAST_RATIO = 0.005, 0.5, 2.0
"""Defaults: min_duration [s], significance (of the largest ratio); and the least |d|/T a
joint needs to count for isolation."""

MIN_SAMPLES = 3
"""An event needs this many samples (its first and two more), whatever ``min_duration``: a
log of a Panda's states at ~100 Hz holds one sample in 5 ms, and a single noisy sample above
a threshold of 0.4 N·m was a false alarm there (tests/test_panda_touches.py)."""

AUTO = "auto"
"""``smooth`` and ``track``'s default: ``SMOOTH`` and ``TRACK`` when the quiet window alone
sets the thresholds, none when a ``threshold`` is given (``detect_contacts`` says why)."""


class DetectorSettings(NamedTuple):
    """The checked settings (``ContactDetector``'s arguments of the same meaning).

    Attributes:
        quiet: the window as (t0, t1, relative) [s] (relative: from the first sample), or None.
        samples: the window as a count of first samples, or None.
        given: the given thresholds T [N·m], (nv,), or None.
        k, floor [N·m], relative_floor: the learned thresholds' rule.
        smooth: the filter's time constant [samples] or None; alpha: its weight per sample.
        hysteresis, settle [s], release, hold [s], min_duration [s], significance.
        rate: 1/track [1/s] (0 without tracking).
        names: the joints' names, nv; on_start, on_end: the callbacks, or None.
    """

    quiet: tuple[float, float, bool] | None
    samples: int | None
    given: np.ndarray | None
    k: float
    floor: float
    relative_floor: float
    smooth: float | None
    alpha: float
    hysteresis: float
    settle: float
    release: float
    hold: float
    rate: float
    min_duration: float
    significance: float
    names: tuple[str, ...]
    on_start: Callable[[float, int], None] | None
    on_end: Callable | None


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


def _positive(name: str, value: object, zero: bool = False, unit: str = "") -> float:
    number = finite_number(name, value, unit)
    if number < 0 or (number == 0 and not zero):
        relation = ">=" if zero else ">"
        raise InvalidInputError(
            f"expected {name} {relation} 0{' ' + unit if unit else ''}, got {value!r}"
        )
    return number


def detector_settings(
    nv: int,
    quiet: object,
    quiet_samples: int | None,
    threshold: float | ArrayLike | None,
    smooth: float | str | None,
    k: float,
    floor: float,
    relative_floor: float,
    hysteresis: float,
    settle: float,
    release: float,
    hold: float,
    track: float | str | None,
    min_duration: float,
    significance: float,
    joint_names: Sequence[str] | None,
    on_start: Callable | None,
    on_end: Callable | None,
) -> DetectorSettings:
    """Check ``ContactDetector``'s arguments (its docstring) for ``nv`` joints.

    Raises:
        InvalidInputError: a bad setting, named.
    """
    samples = None if quiet_samples is None else integer("quiet_samples", quiet_samples, 2)
    if samples is not None:
        quiet = None
    if quiet is None and samples is None and threshold is None:
        raise InvalidInputError("expected quiet= or quiet_samples= or threshold=")
    window = None if quiet is None else _window(quiet)
    learned = (window is not None or samples is not None) and threshold is None
    if isinstance(smooth, str) and smooth == AUTO:
        smooth = SMOOTH if learned else None
    if isinstance(track, str) and track == AUTO:
        track = TRACK if learned else None
    given = None if threshold is None else positive_vector("threshold", threshold, nv)
    k = _positive("k", k)
    smooth = None if smooth is None else _positive("smooth", smooth)
    floor = _positive("floor", floor, zero=True)
    relative_floor = _positive("relative_floor", relative_floor, zero=True)
    h = _positive("hysteresis", hysteresis)
    if h > 1.0:
        raise InvalidInputError(f"expected hysteresis in (0, 1], got {hysteresis!r}")
    settle = _positive("settle", settle, unit="[s]")
    release = _positive("release", release)
    hold = _positive("hold", hold, unit="[s]")
    track = None if track is None else _positive("track", track, unit="[s]")
    least = _positive("min_duration", min_duration, zero=True, unit="[s]")
    share = _positive("significance", significance, zero=True)
    if share >= 1.0:
        raise InvalidInputError(f"expected significance in [0, 1), got {significance!r}")
    if joint_names is None:
        joint_names = tuple(f"joint_{j + 1}" for j in range(nv))
    if isinstance(joint_names, str) or len(joint_names) != nv:
        raise InvalidInputError(f"expected joint_names as {nv} names, got {joint_names!r:.120}")
    for name, fn in (("on_start", on_start), ("on_end", on_end)):
        if fn is not None and not callable(fn):
            raise InvalidInputError(f"expected {name} callable, got {type(fn).__name__}")
    alpha = 0.0 if smooth is None else 1.0 - math.exp(-1.0 / smooth)
    rate = 0.0 if track is None else 1.0 / track
    names = tuple(str(n) for n in joint_names)
    return DetectorSettings(
        window, samples, given, k, floor, relative_floor, smooth, alpha, h, settle, release,
        hold, rate, least, share, names, on_start, on_end,
    )  # fmt: skip
