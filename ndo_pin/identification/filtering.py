"""Velocities and accelerations from a log, by zero-phase low-pass filtering.

The filter is a Butterworth low-pass of order 4 with cut-off ``cutoff`` [Hz] (default
10 Hz), designed for the log's median sample rate and run forwards and backwards
(``scipy.signal.sosfiltfilt``, filtfilt in second-order sections): no delay, an amplitude
response |H(f)|² (order 2·4, −6 dB at the cut-off). The filtered velocity is
differentiated with second-order central differences on the actual time stamps
(``numpy.gradient``), so jitter in the stamps does not bias q̈, though the filter itself
treats the samples as equally spaced. The first and last ``edge`` seconds, where the
filter's start-up transient lives, are dropped.

``estimate_payload`` uses these signals as they are (its other side, the residual, is
already smooth); ``identify`` filters in parallel instead (``parallel``).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ndo_pin.checks import finite_number
from ndo_pin.errors import InvalidInputError

__all__ = ["ORDER", "FilteredMotion", "filter_motion", "kept_samples", "log_rate"]

ORDER = 4
_PERIODS = 4.0  # cut-off periods a log must span at least


class FilteredMotion(NamedTuple):
    """Samples with the edges trimmed and every ``stride``-th kept.

    Attributes:
        index: indices of the kept samples in the log, (n,).
        t: time [s], (n,).
        q: positions, one per joint, unfiltered [rad], (n, nv).
        dq: filtered velocity [rad/s], (n, nv).
        ddq: acceleration of the filtered velocity [rad/s²], (n, nv).
    """

    index: np.ndarray
    t: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray


def log_rate(t: np.ndarray, cutoff: float) -> float:
    """The median sample rate [Hz], after checking the stamps and the cut-off.

    Raises:
        InvalidInputError: fewer than 16 samples, non-increasing stamps, a cut-off at or
            above the Nyquist frequency or below 4 periods over the log.
    """
    if t.ndim != 1 or len(t) < 16:
        raise InvalidInputError(f"expected at least 16 samples in the log, got {len(t)}")
    steps = np.diff(t)
    if not np.all(steps > 0.0):
        raise InvalidInputError(
            f"expected strictly increasing time stamps, got a step of {steps.min():.3g} s"
        )
    rate = 1.0 / float(np.median(steps))
    if not (0.0 < finite_number("cutoff", cutoff, "[Hz]") < 0.5 * rate):
        raise InvalidInputError(
            f"expected a cut-off in (0, {0.5 * rate:.4g}) Hz (Nyquist at the log's median"
            f" rate {rate:.4g} Hz), got {cutoff!r}"
        )
    low = _PERIODS / float(t[-1] - t[0])
    if cutoff < low:  # the filter's start-up would cover the log (and its design is singular)
        raise InvalidInputError(
            f"expected a cut-off of at least {low:.3g} Hz ({_PERIODS:g} periods over the log's"
            f" {t[-1] - t[0]:.3g} s; the low-pass settles in about 4 periods), got {cutoff!r}"
        )
    return rate


def lowpass(x: np.ndarray, cutoff: float, rate: float) -> np.ndarray:
    """The zero-phase Butterworth low-pass of ``x`` along its first axis."""
    from scipy import signal  # here: scipy.signal's import takes about a second

    sos = signal.butter(ORDER, cutoff, fs=rate, output="sos")
    return signal.sosfiltfilt(sos, x, axis=0)


def filter_motion(
    t: np.ndarray,
    q: np.ndarray,
    dq: np.ndarray | None,
    *,
    cutoff: float = 10.0,
    edge: float = 0.2,
    stride: int = 1,
) -> FilteredMotion:
    """Filter a log's velocity, differentiate it, trim the edges and decimate.

    Args:
        t: time stamps, strictly increasing [s], (N,).
        q: positions, one per joint [rad], (N, nv) (a JointLog's ``q``).
        dq: velocities [rad/s], (N, nv); ``None`` to differentiate the filtered positions.
        cutoff: the low-pass cut-off [Hz], below the Nyquist frequency.
        edge: seconds dropped at each end [s], ≥ 0.
        stride: keep every stride-th sample (≥ 1).

    Returns:
        A :class:`FilteredMotion`.

    Raises:
        InvalidInputError: see :func:`log_rate`; a bad stride; a log shorter than 2·edge.
    """
    t = np.asarray(t, dtype=float)
    rate = log_rate(t, cutoff)
    if dq is None:
        velocity = np.gradient(lowpass(q, cutoff, rate), t, axis=0)
    else:
        velocity = lowpass(np.asarray(dq, dtype=float), cutoff, rate)
    ddq = np.gradient(velocity, t, axis=0)
    keep = kept_samples(t, edge, stride)
    return FilteredMotion(keep, t[keep], q[keep], velocity[keep], ddq[keep])


def kept_samples(t: np.ndarray, edge: float, stride: int) -> np.ndarray:
    """Indices of the samples kept: ``edge`` [s] trimmed at both ends (the filter's start-up),
    then every ``stride``-th.

    Raises:
        InvalidInputError: a stride that is not an integer >= 1; nothing left after trimming.
    """
    if not (isinstance(stride, int) and stride >= 1):
        raise InvalidInputError(f"expected an integer stride >= 1, got {stride!r}")
    keep = np.flatnonzero((t >= t[0] + edge) & (t <= t[-1] - edge))[::stride]
    if len(keep) == 0:
        raise InvalidInputError(
            f"expected a log longer than twice the trimmed edge {edge} s, got {t[-1] - t[0]:.3g} s"
        )
    return keep
