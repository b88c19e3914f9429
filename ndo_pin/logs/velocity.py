"""Joint velocity from logged positions: a Savitzky–Golay differentiator.

At each sample a polynomial of degree ``order`` is fitted by least squares to the
``window`` positions centred on it (window = 2m + 1 samples) and differentiated there.

Delay: zero. The window is centred, so the filter is linear phase with no lag (it uses m
samples after the current one: an offline filter). Only the first and last m samples are
fitted on the one-sided edge window and evaluated off centre.

Noise gain: white position noise of standard deviation σ_q (encoder quantisation:
σ_q = resolution/√12) comes out as σ_q̇ = g·σ_q with g = ‖c‖₂, c the filter's
coefficients; for order 1 or 2 on a uniform grid of step h, g = 1/(h·√(Σ i²)),
Σ_{i=−m}^{m} i² = m(m + 1)(2m + 1)/3. The default window = 11, order = 2 at 1 kHz gives
g = 95.3 1/s (:func:`noise_gain`; tested by Monte Carlo). A polynomial of degree ≤ order is
differentiated exactly; a wider window is quieter and attenuates fast motion more.

On a uniform grid this is ``scipy.signal.savgol_filter(q, window, order, deriv=1,
delta=h, mode="interp")``; on a jittered one the same least-squares fit uses each sample's
own time stamp (no resampling), and reduces to the former when the stamps are uniform.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ndo_pin.errors import LogError

__all__ = ["noise_gain", "velocity_from_positions"]

UNIFORM = 1e-9
"""Relative spread of dt under which a grid counts as uniform (scipy's filter is used)."""

MIN_STEP = 1e-9
"""Smallest median sample interval [s] differentiated (1 ns, a ROS stamp's resolution): a
log stamped in finer steps has its time in the wrong unit, and at 5e-324 s the filter's
coefficients 1/h overflow."""


def _check(n: int, window: int, order: int) -> None:
    if not (isinstance(window, int) and window >= 3 and window % 2 == 1):
        raise LogError(f"expected an odd window >= 3 samples, got {window!r}")
    if not (isinstance(order, int) and 1 <= order < window):
        raise LogError(f"expected 1 <= order < window, got order {order!r}, window {window}")
    if n < window:
        raise LogError(f"expected at least window = {window} samples, got {n}")


def noise_gain(window: int = 11, order: int = 2, dt: float = 1e-3) -> float:
    """g = σ_q̇ / σ_q for white position noise on a uniform grid of step dt [1/s]."""
    from scipy.signal import savgol_coeffs  # here: scipy.signal's import takes about a second

    _check(window, window, order)
    return float(np.linalg.norm(savgol_coeffs(window, order, deriv=1, delta=dt)))


def _local_fit(t: np.ndarray, q: np.ndarray, centres: np.ndarray, rows: np.ndarray, order):
    """d/dt at t[centres[j]] of the least-squares polynomial through q[rows[j]]."""
    scale = float(np.median(np.diff(t)))
    offsets = (t[rows] - t[centres][:, None]) / scale  # (J, window), scaled for conditioning
    basis = offsets[:, :, None] ** np.arange(order + 1)  # (J, window, order + 1)
    normal = np.einsum("jwa,jwb->jab", basis, basis)
    rhs = np.einsum("jwa,jwn->jan", basis, q[rows])
    coefficients = np.linalg.solve(normal, rhs)  # (J, order + 1, n)
    slope = coefficients[:, 1]  # the offsets are measured from the evaluation point
    return slope / scale


def velocity_from_positions(
    t: ArrayLike, q: ArrayLike, window: int = 11, order: int = 2
) -> np.ndarray:
    """q̇ [rad/s], (N, n), from positions q (N, n) stamped t (N,) [s] (module docstring).

    Raises:
        LogError: an even or too small window, an order outside [1, window), fewer samples
            than the window.
    """
    t, q = np.asarray(t, dtype=float), np.asarray(q, dtype=float)
    _check(len(t), window, order)
    dt = np.diff(t)
    step = float(np.median(dt))
    if not (np.all(dt > 0) and step >= MIN_STEP):
        raise LogError(
            f"expected strictly increasing t with a median step >= {MIN_STEP:g} s, got a"
            f" median step of {step!r} s (smallest {float(dt.min())!r} s)"
        )
    if np.max(np.abs(dt - step)) <= UNIFORM * step:
        from scipy.signal import savgol_filter  # here: its import takes about a second

        return savgol_filter(q, window, order, deriv=1, delta=step, axis=0, mode="interp")
    half, n = window // 2, len(t)
    out = np.empty_like(q)
    centres = np.arange(half, n - half)
    rows = centres[:, None] + np.arange(-half, half + 1)
    out[centres] = _local_fit(t, q, centres, rows, order)
    for edge in (np.arange(half), np.arange(n - half, n)):  # one-sided, as mode="interp"
        start = 0 if edge[0] == 0 else n - window
        block = np.broadcast_to(np.arange(start, start + window), (len(edge), window))
        out[edge] = _local_fit(t, q, edge, block, order)
    return out
