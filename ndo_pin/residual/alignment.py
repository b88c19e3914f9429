"""Aligning two runs of the same trajectory in time: the lag from their positions.

Two runs of one trajectory (a loaded and an unloaded one for ``estimate_payload``'s
``baseline=``) start at different instants and are sampled with different jitter, so
sample k of one is not sample k of the other. The lag λ with q_b(t + λ) ≈ q_a(t) is found
from the joint positions, which both runs share up to tracking errors:

1. both logs' positions are interpolated to one uniform grid (the finer median period),
   their means removed;
2. the cross-correlation Σ_j Σ_t q_a,j(t) q_b,j(t + λ) over all lags that leave at least
   ``min_overlap`` of the shorter run overlapping (FFT), its maximum taken: the lag with
   the largest agreement (a periodic trajectory has several; they align the same poses);
3. the lag refined below one grid step by the parabola through the peak and its
   neighbours, then by Gauss–Newton steps on Σ‖q_a(t) − q_b(t + λ)‖² (the derivative from
   q_b's finite differences).

Runs that differ by a load also differ in their tracking errors, so the lag that best
matches the positions is off by a fraction of a sample from the one that best matches the
residuals (1 ms on the tests' 1 kHz Panda runs, enough to move a COM by 6 mm).
``estimate_payload`` therefore refines λ within ±``_SPAN`` periods of the baseline by the
payload fit itself: the λ whose baseline-subtracted residual the payload regressor explains
best (least residual after projection on its excited directions). The baseline is read at
t + λ by linear interpolation, only where it exists.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import pinocchio as pin

from ndo_pin.errors import InvalidInputError
from ndo_pin.logs import JointLog

__all__ = ["align_baseline", "resample", "residual_array", "time_lag"]

_SPAN = 2.0  # baseline periods the lag is refined over, either way


def residual_array(f_hat: Any, count: int, nv: int) -> np.ndarray:
    """``f_hat`` (an array or an ``Estimate``) as (count, nv) finite values [N·m]."""
    values = np.asarray(getattr(f_hat, "f_hat", f_hat), dtype=float)
    if values.shape != (count, nv) or not np.all(np.isfinite(values)):
        raise InvalidInputError(
            f"expected f_hat as finite values of shape ({count}, {nv}) (one row per log sample),"
            f" got shape {values.shape}"
        )
    return values


def resample(at: np.ndarray, t: np.ndarray, values: np.ndarray) -> np.ndarray:
    """``values`` (N, nv) at stamps ``t`` linearly interpolated to ``at``, (n, nv)."""
    return np.column_stack([np.interp(at, t, column) for column in values.T])


def align_baseline(
    baseline: Any, log: JointLog, model: pin.Model, low: float, high: float
) -> tuple[Callable[[float], np.ndarray], float, float, float, float]:
    """The unloaded run's residual as a function of the lag, and where it can be read.

    Args:
        baseline: (unloaded JointLog, its f_hat).
        log: the loaded run, in the model's joint order.
        model: the model.
        low, high: the window asked for [s] (±inf for open ends).

    Returns:
        (λ ↦ the baseline's f̂ at the log's stamps t + λ, (N, nv) [N·m]; low and high
        narrowed to where the baseline exists, by ``_SPAN`` periods of slack; λ from the
        positions [s]; the baseline's median period [s]).

    Raises:
        InvalidInputError: a malformed pair, or a baseline covering less than half the window.
    """
    if not (isinstance(baseline, tuple | list) and len(baseline) == 2):
        size = f" of {len(baseline)}" if isinstance(baseline, tuple | list) else ""
        raise InvalidInputError(
            "expected baseline as a pair (unloaded JointLog, its f_hat), got"
            f" {type(baseline).__name__}{size}"
        )
    base_log, base_f = baseline
    if not isinstance(base_log, JointLog):
        raise InvalidInputError(
            f"expected baseline[0] as the unloaded run's JointLog, got {type(base_log).__name__}"
        )
    base_log = base_log.for_model(model)
    try:
        base = residual_array(base_f, len(base_log.t), model.nv)
    except InvalidInputError as exc:
        raise InvalidInputError(f"baseline[1]: {exc}") from None
    if len(base_log.t) < 16:
        raise InvalidInputError(
            f"expected a baseline of at least 16 samples to align, got {len(base_log.t)}"
        )
    lag = time_lag(log.t, log.q, base_log.t, base_log.q)
    step = float(np.median(np.diff(base_log.t)))
    wanted = min(high, log.t[-1]) - max(low, log.t[0])
    slack = _SPAN * step
    low = max(low, base_log.t[0] - lag + slack)
    high = min(high, base_log.t[-1] - lag - slack)
    if high - low < 0.5 * wanted:
        raise InvalidInputError(
            f"expected baseline to cover at least half of the {wanted:.4g} s window"
            f" (aligned, lag {lag:.4g} s), it covers {max(high - low, 0.0):.4g} s"
        )

    def shifted(at_lag: float) -> np.ndarray:
        return resample(log.t + at_lag, base_log.t, base)

    return shifted, low, high, lag, step


def _on_grid(t: np.ndarray, q: np.ndarray, grid: np.ndarray) -> np.ndarray:
    return np.column_stack([np.interp(grid, t, column) for column in q.T])


def time_lag(
    t_a: np.ndarray,
    q_a: np.ndarray,
    t_b: np.ndarray,
    q_b: np.ndarray,
    min_overlap: float = 0.5,
) -> float:
    """λ [s] such that run b at t + λ is in the pose of run a at t.

    Args:
        t_a, q_a: stamps [s] (N,) and positions [rad] (N, nv) of run a.
        t_b, q_b: the same of run b, (M,), (M, nv).
        min_overlap: the smallest overlap considered, a share of the shorter run's duration.

    Raises:
        InvalidInputError: runs with no motion to align on.
    """
    step = min(float(np.median(np.diff(t_a))), float(np.median(np.diff(t_b))))
    grid_a = np.arange(t_a[0], t_a[-1], step)
    grid_b = np.arange(t_b[0], t_b[-1], step)
    a = _on_grid(t_a, q_a, grid_a)
    b = _on_grid(t_b, q_b, grid_b)
    a, b = a - a.mean(axis=0), b - b.mean(axis=0)
    if not (np.any(np.ptp(a, axis=0) > 1e-6) and np.any(np.ptp(b, axis=0) > 1e-6)):
        raise InvalidInputError(
            "expected motion in both runs to align baseline= on, got a run standing still"
        )
    n = len(a) + len(b) - 1
    size = 1 << (n - 1).bit_length()
    spectrum = np.fft.rfft(b, size, axis=0) * np.conj(np.fft.rfft(a, size, axis=0))
    correlation = np.fft.irfft(spectrum, size, axis=0).sum(axis=1)  # index s: b[i + s]·a[i]
    shifts = np.arange(-(len(a) - 1), len(b))
    correlation = np.concatenate([correlation[-(len(a) - 1) :], correlation[: len(b)]])
    overlap = np.minimum(len(a), len(b) - shifts) - np.maximum(0, -shifts)
    allowed = overlap >= min_overlap * min(len(a), len(b))
    correlation = np.where(allowed, correlation, -np.inf)
    best = int(np.argmax(correlation))
    shift = float(shifts[best])
    if 0 < best < len(correlation) - 1 and np.all(np.isfinite(correlation[best - 1 : best + 2])):
        low, mid, high = correlation[best - 1 : best + 2]
        curvature = low - 2 * mid + high
        if curvature < 0:
            shift += 0.5 * (low - high) / curvature
    lag = grid_b[0] - grid_a[0] + shift * step
    velocity_b = np.gradient(q_b, t_b, axis=0)
    for _ in range(3):  # Gauss–Newton on the overlap
        at = t_a + lag
        inside = (at >= t_b[0]) & (at <= t_b[-1])
        error = _on_grid(t_b, q_b, at[inside]) - q_a[inside]
        slope = _on_grid(t_b, velocity_b, at[inside])
        denominator = float(np.sum(slope * slope))
        if denominator <= 0.0:
            break
        lag -= float(np.sum(slope * error)) / denominator
    return float(lag)
