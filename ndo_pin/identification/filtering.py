"""Accelerations from logged velocities, by zero-phase low-pass filtering then differentiation.

The filter is a Butterworth low-pass of order ``order`` (default 4) with cut-off ``cutoff``
[Hz] (default 10 Hz), designed for the log's median sample rate and run forwards and
backwards (``scipy.signal.sosfiltfilt``, filtfilt in second-order sections): no delay, an
amplitude response |H(f)|² (order 2·4, −6 dB at the cut-off). The filtered velocity is
differentiated with second-order central differences on the actual time stamps
(``numpy.gradient``), so jitter in the stamps does not bias q̈, though the filter itself
treats the samples as equally spaced.

The motor torque is NOT filtered by default: its noise is output noise, which least squares
averages without bias, whereas the Coulomb friction in it switches within milliseconds at
each velocity reversal (tanh(q̇/v_s) with a small v_s), content far above any useful cut-off
that the regressor's own tanh column keeps; a low-passed τ next to a sharp column biases the
friction (measured: viscous off by up to 100 % with a 10 Hz filter on τ, within 5 % without).
``filter_torque=True`` filters it anyway (for torque signals with structured high-frequency
content such as a ripple). The cut-off must lie above the motion's bandwidth (an excitation
up to ~2 Hz with its harmonics: 10 Hz) and below the noise; the first and last ``edge``
seconds, where a filter's start-up transient lives, are dropped.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from scipy import signal

from ndo_pin.errors import InvalidInputError

__all__ = ["FilteredMotion", "filter_motion"]


class FilteredMotion(NamedTuple):
    """Samples ready for the regressor, with the edges trimmed and every ``stride``-th kept.

    Attributes:
        index: indices of the kept samples in the log, (n,).
        t: time [s], (n,).
        q: positions, one per joint, unfiltered [rad], (n, nv).
        dq: filtered velocity [rad/s], (n, nv).
        ddq: acceleration of the filtered velocity [rad/s²], (n, nv).
        tau: motor torque, filtered if asked [N·m], (n, nv).
    """

    index: np.ndarray
    t: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray
    tau: np.ndarray


def _lowpass(x: np.ndarray, cutoff: float, rate: float, order: int) -> np.ndarray:
    sos = signal.butter(order, cutoff, fs=rate, output="sos")
    return signal.sosfiltfilt(sos, x, axis=0)


def filter_motion(
    t: np.ndarray,
    q: np.ndarray,
    dq: np.ndarray | None,
    tau: np.ndarray,
    *,
    cutoff: float = 10.0,
    order: int = 4,
    edge: float = 0.2,
    stride: int = 1,
    filter_torque: bool = False,
) -> FilteredMotion:
    """Filter a log's velocity, differentiate the velocity, trim and decimate.

    Args:
        t: time stamps, strictly increasing [s], (N,).
        q: positions, one per joint [rad], (N, nv) (a JointLog's ``q``).
        dq: velocities [rad/s], (N, nv); ``None`` to differentiate the filtered positions.
        tau: motor torques [N·m], (N, nv).
        cutoff: the low-pass cut-off [Hz], below the Nyquist frequency.
        order: Butterworth order (applied twice by the zero-phase pass).
        edge: seconds dropped at each end [s], ≥ 0.
        stride: keep every stride-th sample (≥ 1; decimating an unfiltered τ loses averaging).
        filter_torque: low-pass τ with the same filter (see the module docstring).

    Returns:
        A :class:`FilteredMotion`.

    Raises:
        InvalidInputError: too few samples, non-increasing stamps, a cut-off at or above
            the Nyquist frequency.
    """
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or len(t) < 16:
        raise InvalidInputError(f"expected at least 16 samples in the log, got {len(t)}")
    steps = np.diff(t)
    if not np.all(steps > 0.0):
        raise InvalidInputError(
            f"expected strictly increasing time stamps, got a step of {steps.min():.3g} s"
        )
    rate = 1.0 / float(np.median(steps))
    if not (math.isfinite(cutoff) and 0.0 < cutoff < 0.5 * rate):
        raise InvalidInputError(
            f"expected a cut-off in (0, {0.5 * rate:.4g}) Hz (Nyquist at the log's median"
            f" rate {rate:.4g} Hz), got {cutoff!r}"
        )
    if dq is None:
        velocity = np.gradient(_lowpass(q, cutoff, rate, order), t, axis=0)
    else:
        velocity = _lowpass(np.asarray(dq, dtype=float), cutoff, rate, order)
    ddq = np.gradient(velocity, t, axis=0)
    torque = np.asarray(tau, dtype=float)
    if filter_torque:
        torque = _lowpass(torque, cutoff, rate, order)
    if not (isinstance(stride, int) and stride >= 1):
        raise InvalidInputError(f"expected an integer stride >= 1, got {stride!r}")
    keep = np.flatnonzero((t >= t[0] + edge) & (t <= t[-1] - edge))[::stride]
    if len(keep) == 0:
        raise InvalidInputError(
            f"expected a log longer than twice the trimmed edge {edge} s, got {t[-1] - t[0]:.3g} s"
        )
    return FilteredMotion(keep, t[keep], q[keep], velocity[keep], ddq[keep], torque[keep])
