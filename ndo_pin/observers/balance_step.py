"""The momentum-balance observers' updates, compiled (numba): one call per sample.

``compile()`` of the sliding-mode, Kalman and filtered-dynamics observers switches their
``_step`` to these kernels. Each forms p = M q̇, β = Cᵀq̇ − G and f̄ of the new sample as
``balance.MomentumBalanceObserver._step`` does, in the same order, and then the observer's
filter as its ``_filter`` writes it; only p = M q̇ and Cᵀq̇ are summed in a plain loop
instead of by BLAS, so the estimates agree to rounding (tests/test_observer_family.py).
The kernels return new arrays and change none they are given, so a rejected sample leaves
the observer untouched. Imported only by ``compile()``: importing numba takes a while.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["fdo_update", "kalman_update", "smo_update"]


@njit(cache=True, inline="always")
def _balance(M, C, G, dq, tau, dt, p0, b0):  # pragma: no cover - compiled
    """(p, β) of the new sample and f̄ of the interval, each (nv,)."""
    n = dq.shape[0]
    inverse = 1.0 / dt
    p1, b1, mean = np.empty(n), np.empty(n), np.empty(n)
    for i in range(n):
        momentum = 0.0
        beta = 0.0
        for j in range(n):
            momentum += M[i, j] * dq[j]
            beta += C[j, i] * dq[j]
        beta -= G[i]
        p1[i], b1[i] = momentum, beta
        mean[i] = (momentum - p0[i]) * inverse - tau[i] - 0.5 * (b0[i] + beta)
    return p1, b1, mean


@njit(cache=True)
def smo_update(M, C, G, dq, tau, dt, p0, b0, sigma, error, gains):  # pragma: no cover
    """Super-twisting step; gains (4, nv) rows T₁, T₂, S₁, S₂. Returns p, β, σ, e."""
    p1, b1, mean = _balance(M, C, G, dq, tau, dt, p0, b0)
    n = dq.shape[0]
    new_sigma, new_error = np.empty(n), np.empty(n)
    for i in range(n):
        e = error[i]
        root = math.sqrt(abs(e)) * np.sign(e)
        e = e + dt * (sigma[i] - mean[i] - gains[1, i] * e - gains[0, i] * root)
        new_sigma[i] = sigma[i] - dt * (gains[2, i] * np.sign(e) + gains[3, i] * e)
        new_error[i] = e
    return p1, b1, new_sigma, new_error


@njit(cache=True)
def kalman_update(M, C, G, dq, tau, dt, p0, b0, f, error, cov, params, steady):  # pragma: no cover
    """Kalman step; params (4, nv) rows σ_v², r, steady K_p, K_f; cov (3, nv). Returns p,
    β, f̂, d, covariance."""
    p1, b1, mean = _balance(M, C, G, dq, tau, dt, p0, b0)
    n = dq.shape[0]
    new_f, new_error, new_cov = np.empty(n), np.empty(n), np.empty((3, n))
    for i in range(n):
        innovation = dt * (mean[i] - f[i]) - error[i]
        if steady:
            gain_p, gain_f = params[2, i], params[3, i]
            new_cov[0, i], new_cov[1, i], new_cov[2, i] = cov[0, i], cov[1, i], cov[2, i]
        else:
            variance = 0.0
            for j in range(n):
                variance += M[i, j] * M[i, j] * params[0, j]
            process = (params[1, i] * dt) ** 2
            c = cov[2, i] + process
            b = cov[1, i] + dt * cov[2, i]
            a = cov[0, i] + dt * (cov[1, i] + b)
            total = a + variance
            gain_p, gain_f = a / total, b / total
            new_cov[0, i], new_cov[1, i] = gain_p * variance, gain_f * variance
            new_cov[2, i] = c - b * gain_f
        new_error[i] = (gain_p - 1.0) * innovation
        new_f[i] = f[i] + gain_f * innovation
    return p1, b1, new_f, new_error, new_cov


@njit(cache=True)
def fdo_update(M, C, G, dq, tau, dt, p0, b0, f, pole):  # pragma: no cover - compiled
    """Tustin step with the pole a per joint. Returns p, β, f̂."""
    p1, b1, mean = _balance(M, C, G, dq, tau, dt, p0, b0)
    return p1, b1, mean + pole * (f - mean)


@njit(cache=True)
def smo_rows(mean, dts, sigma, error, gains, out):  # pragma: no cover - compiled
    """``smo_update``'s filter over a chunk's f̄ rows (m, nv) into ``out``; returns the final
    (σ, e), new arrays."""
    sigma, error = sigma.copy(), error.copy()
    for k in range(mean.shape[0]):
        dt = dts[k]
        for i in range(sigma.shape[0]):
            e = error[i]
            root = math.sqrt(abs(e)) * np.sign(e)
            e = e + dt * (sigma[i] - mean[k, i] - gains[1, i] * e - gains[0, i] * root)
            sigma[i] = sigma[i] - dt * (gains[2, i] * np.sign(e) + gains[3, i] * e)
            error[i] = e
        out[k] = sigma
    return sigma, error


@njit(cache=True)
def kalman_rows(mean, dts, masses, f, error, cov, params, steady, out):  # pragma: no cover
    """``kalman_update``'s filter over a chunk (masses (m, nv, nv): M at each new sample);
    returns the final (f̂, d, covariance), new arrays."""
    n = f.shape[0]
    f, error, cov = f.copy(), error.copy(), cov.copy()
    for k in range(mean.shape[0]):
        dt = dts[k]
        for i in range(n):
            innovation = dt * (mean[k, i] - f[i]) - error[i]
            if steady:
                gain_p, gain_f = params[2, i], params[3, i]
            else:
                variance = 0.0
                for j in range(n):
                    variance += masses[k, i, j] * masses[k, i, j] * params[0, j]
                process = (params[1, i] * dt) ** 2
                c = cov[2, i] + process
                b = cov[1, i] + dt * cov[2, i]
                a = cov[0, i] + dt * (cov[1, i] + b)
                total = a + variance
                gain_p, gain_f = a / total, b / total
                cov[0, i], cov[1, i], cov[2, i] = (
                    gain_p * variance,
                    gain_f * variance,
                    c - b * gain_f,
                )
            error[i] = (gain_p - 1.0) * innovation
            f[i] = f[i] + gain_f * innovation
        out[k] = f
    return f, error, cov


@njit(cache=True)
def fdo_rows(mean, dts, f, omega, out):  # pragma: no cover - compiled
    """``fdo_update``'s filter over a chunk; returns the final f̂, a new array."""
    f = f.copy()
    for k in range(mean.shape[0]):
        for i in range(f.shape[0]):
            scaled = omega[i] * dts[k]
            pole = (2.0 - scaled) / (2.0 + scaled)
            f[i] = mean[k, i] + pole * (f[i] - mean[k, i])
        out[k] = f
    return f
