"""The steady state of the per-joint Kalman filter of ``kalman``, in closed form up to one root.

Per joint the filter's model is x = (p, f): p_k+1 = p_k + dt (u_k + f_k), f_k+1 = f_k + w_k,
var(w_k) = W = (r dt)², and the measurement y_k = p_k + v_k, var(v_k) = V. With the predicted
(a priori) covariance [[a, b], [b, c]] and S = a + V, the discrete Riccati equation's fixed
point satisfies b² = W S, a² = dt b (a + 2V) and c = a b/(dt S) + W. Writing a = α V and
λ = dt √(W/V) = r dt²/√V (the tracking index), α is the positive root of

    α² = λ (α + 2) √(1 + α),

found here by bisection on log α in [√(2λ), α_hi] (α ≥ √(2λ) because the right side is at
least 2λ). For small λ, α ≈ √(2λ) and the filter is the continuous one with gains
[√2 ω, ω²], ω = √(r/√V): f̂ = ω²/(s² + √2 ω s + ω²) f_dis. Tested against SciPy's DARE solver.
"""

from __future__ import annotations

import numpy as np

__all__ = ["steady_covariance"]


def _residual(alpha: np.ndarray, index: np.ndarray) -> np.ndarray:
    return alpha * alpha - index * (alpha + 2.0) * np.sqrt(1.0 + alpha)


def steady_covariance(dt: float, rate: np.ndarray, variance: np.ndarray) -> np.ndarray:
    """The steady predicted covariance per joint.

    Args:
        dt: the sampling interval [s], > 0.
        rate: r [N·m/s], (nv,), > 0: the disturbance's increments have σ = r·dt per step.
        variance: V [(N·m·s)²], (nv,), > 0: the variance of each measured momentum.

    Returns:
        (3, nv): a [(N·m·s)²], b [N²·m²·s], c [(N·m)²] of [[a, b], [b, c]].
    """
    process = (rate * dt) ** 2
    index = dt * np.sqrt(process / variance)
    low = np.sqrt(2.0 * index)
    high = 2.0 * low + 2.0 * index + 2.0
    while np.any(_residual(high, index) <= 0.0):  # not reached for λ ≥ 0; kept as a guard
        high = np.where(_residual(high, index) <= 0.0, 2.0 * high, high)
    for _ in range(200):
        middle = np.sqrt(low * high)
        below = _residual(middle, index) <= 0.0
        low, high = np.where(below, middle, low), np.where(below, high, middle)
        if np.all(high - low <= 4e-16 * high):
            break
    alpha = 0.5 * (low + high)
    a = alpha * variance
    innovation = a + variance
    b = np.sqrt(process * innovation)
    c = a * b / (dt * innovation) + process
    return np.array([a, b, c])
