"""The sample-by-sample recursions of the observers, compiled (numba), and batched dynamics.

Each recursion is the one in the observer's ``_step`` with the rigid-body terms computed
beforehand for a whole chunk of samples: RNEA for every sample at once by Pinocchio's
``rneaInParallel`` (the same algorithm as ``pin.rnea``, so the same bits), the mass matrices
by a CRBA loop. Only the small implicit filter, which needs the previous estimate, runs
sample by sample, in compiled code. Index k is the interval [t_k, t_k+1]; ``out[k]`` is the
estimate at t_k+1.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from numba import njit

__all__ = [
    "coriolis_matrices",
    "lowpass_filter",
    "mass_matrices",
    "momentum_filter",
    "ndo_implicit_filter",
    "ndo_momentum_filter",
    "rnea_batch",
    "transposed_products",
]


def rnea_batch(pool: pin.ModelPool, threads: int, q: np.ndarray, v: np.ndarray, a: np.ndarray):
    """RNEA(q_k, v_k, a_k) for every row [N·m], (m, nv), from (m, nq), (m, nv), (m, nv)."""
    # Row-major (m, n) arrays are column-major (n, m) matrices: the transposes are free.
    q, v, a = (np.ascontiguousarray(x) for x in (q, v, a))
    # At nv = 1 the bindings hand back a vector (m,), not a (1, m) matrix.
    return pin.rneaInParallel(threads, pool, q.T, v.T, a.T).reshape(v.shape[::-1]).T


def mass_matrices(model: pin.Model, data: pin.Data, q: np.ndarray) -> np.ndarray:
    """M(q_k) for every row of q (m, nq) [kg·m²], (m, nv, nv), by CRBA."""
    out = np.empty((len(q), model.nv, model.nv))
    crba = pin.crba
    for k, qk in enumerate(q):
        out[k] = crba(model, data, qk)
    return out


def coriolis_matrices(model: pin.Model, data: pin.Data, q: np.ndarray, v: np.ndarray):
    """C(q_k, v_k) for every row [N·m·s], (m, nv, nv), by Pinocchio's Coriolis matrix (the
    one with Ṁ = C + Cᵀ): no batched call gives it, so this is the one per-sample loop."""
    out = np.empty((len(q), model.nv, model.nv))
    coriolis = pin.computeCoriolisMatrix
    for qk, vk, ck in zip(q, v, out, strict=True):
        ck[:] = coriolis(model, data, qk, vk)
    return out


@njit(cache=True)
def transposed_products(matrices, v, out):  # pragma: no cover - compiled
    """out_k = A_kᵀ v_k for A (m, n, n) and v (m, n), into out (m, n)."""
    n = v.shape[1]
    for k in range(v.shape[0]):
        for i in range(n):
            total = 0.0
            for j in range(n):
                total += matrices[k, j, i] * v[k, j]
            out[k, i] = total
    return out


@njit(cache=True)
def _solve_into(a, b, x):  # pragma: no cover - compiled
    """x = a⁻¹ b by Gaussian elimination with partial pivoting (LAPACK's getrf/getrs
    strategy); ``a`` and ``b`` are overwritten. Returns False if a pivot is zero."""
    n = b.shape[0]
    for col in range(n):
        pivot = col
        for row in range(col + 1, n):
            if abs(a[row, col]) > abs(a[pivot, col]):
                pivot = row
        if a[pivot, col] == 0.0:
            return False
        if pivot != col:
            for j in range(n):
                a[col, j], a[pivot, j] = a[pivot, j], a[col, j]
            b[col], b[pivot] = b[pivot], b[col]
        for row in range(col + 1, n):
            factor = a[row, col] / a[col, col]
            for j in range(col + 1, n):
                a[row, j] -= factor * a[col, j]
            b[row] -= factor * b[col]
    for row in range(n - 1, -1, -1):
        total = b[row]
        for j in range(row + 1, n):
            total -= a[row, j] * x[j]
        x[row] = total / a[row, row]
    return True


@njit(cache=True)
def _filter_step(mass, dt, gain, rhs, f, work, x):  # pragma: no cover - compiled
    """f += dt·Y (M + dt·Y)⁻¹ rhs, in place; False if M + dt·Y is singular."""
    n = f.shape[0]
    for i in range(n):
        for j in range(n):
            work[i, j] = mass[i, j] + dt * gain[i, j]
    if not _solve_into(work, rhs, x):
        return False
    for i in range(n):
        total = 0.0
        for j in range(n):
            total += (dt * gain[i, j]) * x[j]
        f[i] += total
    return True


@njit(cache=True)
def ndo_momentum_filter(residual, mass, dts, gain, f0, out):  # pragma: no cover - compiled
    """f_k+1 = f_k + dt·Y (M_k + dt·Y)⁻¹ (f̄_k − f_k); returns the first singular k or −1."""
    n = f0.shape[0]
    f, rhs, x, work = f0.copy(), np.empty(n), np.empty(n), np.empty((n, n))
    for k in range(residual.shape[0]):
        for i in range(n):
            rhs[i] = residual[k, i] - f[i]
        if not _filter_step(mass[k], dts[k], gain, rhs, f, work, x):
            return k
        out[k] = f
    return -1


@njit(cache=True)
def ndo_implicit_filter(target, mass, dq, dts, gain, f0, out):  # pragma: no cover - compiled
    """Implicit Euler on ψ, target_k = C q̇_k + G − τ_k; returns the first singular k or −1."""
    n = f0.shape[0]
    f, rhs, x, work = f0.copy(), np.empty(n), np.empty(n), np.empty((n, n))
    momentum0, momentum1 = np.empty(n), np.empty(n)
    for k in range(target.shape[0]):
        for i in range(n):
            m0, m1 = 0.0, 0.0
            for j in range(n):
                m0 += gain[i, j] * dq[k, j]
                m1 += gain[i, j] * dq[k + 1, j]
            momentum0[i], momentum1[i] = m0, m1
        for i in range(n):
            f[i] -= momentum0[i]  # ψ
            rhs[i] = (target[k, i] - momentum0[i]) - f[i]
        if not _filter_step(mass[k], dts[k], gain, rhs, f, work, x):
            return k
        for i in range(n):
            f[i] += momentum1[i]
        out[k] = f
    return -1


@njit(cache=True)
def momentum_filter(momentum, beta, tau, dts, rates, f0, out):  # pragma: no cover - compiled
    """r_k+1 = f̄_k + exp(−K dt)(r_k − f̄_k) for a diagonal K = diag(rates)."""
    f = f0.copy()
    for k in range(dts.shape[0]):
        inverse = 1.0 / dts[k]
        for i in range(f.shape[0]):
            mean = (momentum[k + 1, i] - momentum[k, i]) * inverse - tau[k, i]
            mean -= 0.5 * (beta[k, i] + beta[k + 1, i])
            f[i] = mean + np.exp(-dts[k] * rates[i]) * (f[i] - mean)
        out[k] = f
    return f


@njit(cache=True)
def lowpass_filter(residual, dts, omega, stages, out):  # pragma: no cover - compiled
    """The DOB's cascade of first-order sections; ``stages`` (order, nv) advances in place."""
    for k in range(residual.shape[0]):
        blend = -np.expm1(-omega * dts[k])
        for i in range(stages.shape[1]):
            signal = residual[k, i]
            for s in range(stages.shape[0]):
                stages[s, i] += blend * (signal - stages[s, i])
                signal = stages[s, i]
            out[k, i] = signal
    return stages
