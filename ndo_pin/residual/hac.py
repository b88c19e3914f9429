"""Standard errors of a least-squares fit whose residuals are correlated in time.

An observer's residual is filtered (its lag 1/K), the motion is low-passed, and what the
model gets wrong (friction, inertia errors) repeats with the trajectory: consecutive
samples' errors are far from independent, and σ̂²(AᵀA)⁻¹ understates the spread of the
estimate by about √(correlation time / sample period). The heteroscedasticity and
autocorrelation consistent (HAC) covariance of Newey and West (W. K. Newey, K. D. West,
"A simple, positive semi-definite, heteroskedasticity and autocorrelation consistent
covariance matrix", Econometrica 55(3):703–708, 1987) does not assume independence:

    Cov(x̂) = (AᵀA)⁻¹ S (AᵀA)⁻¹,   S = Σ_{|l| ≤ L} (1 − |l|/(L + 1)) Σ_k g_k g_{k+l}ᵀ

with g_k = A_kᵀ e_k the score of sample k (its rows, one per joint, summed) and Bartlett
weights, which keep S positive semidefinite. The bandwidth L [samples] is taken from the
data by the AR(1) plug-in rule of D. W. K. Andrews ("Heteroskedasticity and autocorrelation
consistent covariance matrix estimation", Econometrica 59(3):817–858, 1991):
L = 1.1447 (α n)^{1/3}, α = Σ 4ρ²σ⁴/((1−ρ)⁶(1+ρ)²) / Σ σ⁴/(1−ρ)⁴ over the score's
components, ρ and σ² their lag-one autocorrelation and innovation variance (at least 1, at
most half the samples). The effective sample size, n times the
ratio of the naive to the HAC variance of the first parameter, is reported with it.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

__all__ = ["HacCovariance", "hac_covariance"]


class HacCovariance(NamedTuple):
    """``covariance`` of x, (c, c); ``bandwidth`` L [samples]; ``effective_samples`` [1]."""

    covariance: np.ndarray
    bandwidth: int
    effective_samples: float


def _bandwidth(g: np.ndarray) -> int:
    """Andrews' AR(1) plug-in bandwidth for Bartlett weights, in samples."""
    centred = g - g.mean(axis=0)
    n = len(centred)
    denominator = np.sum(centred[:-1] ** 2, axis=0)
    used = denominator > 0  # a parameter no sample excites has a zero score: left out
    if not np.any(used):
        return 1
    head, tail = centred[1:, used], centred[:-1, used]
    rho = np.clip(np.sum(head * tail, axis=0) / denominator[used], -0.99, 0.99)
    sigma2 = np.sum((head - rho * tail) ** 2, axis=0) / max(n - 1, 1)
    numerator = np.sum(4 * rho**2 * sigma2**2 / ((1 - rho) ** 6 * (1 + rho) ** 2))
    alpha = numerator / np.sum(sigma2**2 / (1 - rho) ** 4)
    return int(np.clip(np.floor(1.1447 * (alpha * n) ** (1 / 3)), 1, max(n // 2, 1)))


def hac_covariance(A: np.ndarray, error: np.ndarray, inverse: np.ndarray, nv: int) -> HacCovariance:
    """Newey–West covariance of x̂ = pinv(A) b (module docstring).

    Args:
        A: the design, (n·nv, c), rows sample-major.
        error: the residual b − A x̂, (n·nv,).
        inverse: (AᵀA)⁻¹ (or its pseudo-inverse on the excited directions), (c, c).
        nv: rows per sample.
    """
    c = A.shape[1]
    g = (A * error[:, None]).reshape(-1, nv, c).sum(axis=1)  # (n, c)
    n = len(g)
    L = _bandwidth(g)
    S = g.T @ g
    for lag in range(1, L + 1):
        block = g[lag:].T @ g[:-lag]
        S += (1.0 - lag / (L + 1.0)) * (block + block.T)
    covariance = inverse @ S @ inverse
    naive = inverse * (error @ error) / max(len(error) - c, 1)
    ratio = naive[0, 0] / covariance[0, 0] if covariance[0, 0] > 0 else 1.0
    return HacCovariance(covariance, L, float(n * min(ratio, 1.0)))
