"""The gain SDP of :func:`ndo_pin.design_gain`, written in Clarabel's conic form directly.

Per sampled (q, q̇) the LMI D (Y + Yᵀ − Ṁ − 2β M) D ⪰ 0 is affine in x = (Y's free entries,
β), so its packed triangle is b − A x with constant A, b: a few NumPy products per LMI. cvxpy
reached the same solver through its canonicalisation, about 90 % of a design's time (1.4 of
1.6 s per solve on the 3R arm with 150 LMIs; the solve itself is ~0.05 s), paid again at
every cutting-plane round because the constraint list grows.

Clarabel's form: minimise qᵀx subject to A x + s = b, s in a product of cones; a PSD cone
packs the upper triangle column by column with off-diagonal entries times √2 (its
``PSDTriangleConeT``); a second-order cone is (t, v) with ‖v‖ ≤ t.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from ndo_pin.errors import GainError
from ndo_pin.observers.gains import lower_triangular_ones
from ndo_pin.solvers import solve_conic

__all__ = ["gain_basis", "solve_gain_sdp"]


def _packing(nv: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rows, columns and weights (√2 off the diagonal) of the packed upper triangle."""
    cols, rows = np.tril_indices(nv)  # (0,0), (0,1), (1,1), (0,2), …: column by column
    return rows, cols, np.where(rows == cols, 1.0, math.sqrt(2.0))


def gain_basis(nv: int, shape: str) -> np.ndarray:
    """Y = Σᵢ xᵢ Bᵢ: the basis (p, nv, nv) of the gains of a shape (``design_gain``'s SHAPES).

    "symmetric": one Bᵢ per entry of the upper triangle (both entries set); "diagonal": one
    per joint; "paper": the single X of Y = c·X.
    """
    if shape == "paper":
        return lower_triangular_ones(nv)[None].astype(float)
    if shape == "diagonal":
        return np.array([np.diag(row) for row in np.eye(nv)])
    rows, cols, _ = _packing(nv)
    basis = np.zeros((len(rows), nv, nv))
    basis[np.arange(len(rows)), rows, cols] = 1.0
    basis[np.arange(len(rows)), cols, rows] = 1.0
    return basis


def solve_gain_sdp(
    mdots: Sequence[np.ndarray],
    masses: Sequence[np.ndarray] | np.ndarray,
    sigma: np.ndarray,
    shape: str,
    budget: float | None,
    rate: float | None,
) -> tuple[np.ndarray | None, float, str]:
    """One SDP: the fastest β within a noise budget (``rate`` None) or the least ‖Y Σ‖_F at
    a given rate.

    Args:
        mdots: Ṁ(q, q̇) per LMI, each (nv, nv).
        masses: M(q) per LMI, (m, nv, nv).
        sigma: velocity noise per joint, (nv,).
        shape: "symmetric", "diagonal" or "paper".
        budget: the bound on ‖Y Σ‖_F (with ``rate`` None).
        rate: the required β [1/s] (with ``budget`` None).

    Returns:
        (Y (nv, nv) or None if no solution, β [1/s] or NaN, status as cvxpy names it:
        "optimal", "optimal_inaccurate", "infeasible", "unbounded", ...).

    Raises:
        GainError: non-finite data, Clarabel's numerical failure or panic.
    """
    masses = np.asarray(masses, dtype=float)
    mdots = np.asarray(mdots, dtype=float)
    m, nv = masses.shape[0], len(sigma)
    basis = gain_basis(nv, shape)  # (p, nv, nv)
    p = len(basis)
    # D = diag(1/√mean Mᵢᵢ): the same feasible set, entries of order one for the solver
    scale = 1.0 / np.sqrt(np.mean(np.diagonal(masses, axis1=1, axis2=2), axis=0))
    outer = np.outer(scale, scale)
    rows, cols, weight = _packing(nv)
    tri = len(rows)

    def packed(matrices: np.ndarray) -> np.ndarray:  # (..., nv, nv) → (..., tri), D·D applied
        return (matrices * outer)[..., rows, cols] * weight

    sym = packed(basis + basis.transpose(0, 2, 1))  # (p, tri): Y + Yᵀ per basis gain
    n = p + 1  # x = (gain coordinates, β) or (gain coordinates, t) for the noise epigraph
    a_lmi = np.zeros((m, tri, n))
    a_lmi[:, :, :p] = -sym.T
    if rate is None:
        a_lmi[:, :, p] = 2.0 * packed(masses)
        b_lmi = -packed(mdots)
    else:
        b_lmi = -packed(mdots + 2.0 * rate * masses)
    noise = (basis * sigma).reshape(p, nv * nv).T  # vec(Y Σ) = noise @ x[:p]
    a_soc = np.zeros((1 + nv * nv, n))
    a_soc[1:, :p] = -noise
    b_soc = np.zeros(1 + nv * nv)
    cost = np.zeros(n)
    if rate is None:
        b_soc[0] = budget
        cost[p] = -1.0  # maximise β
    else:
        a_soc[0, p] = -1.0  # t ≥ ‖Y Σ‖_F, minimised
        cost[p] = 1.0
    A = np.vstack([a_lmi.reshape(m * tri, n), a_soc])
    b = np.concatenate([b_lmi.ravel(), b_soc])
    cones = [("psd", nv)] * m + [("soc", 1 + nv * nv)]
    x, status = solve_conic(cost, A, b, cones, "the gain SDP", GainError)
    if x is None:
        return None, math.nan, status
    gain = np.tensordot(x[:p], basis, axes=1)
    return gain, (float(x[p]) if rate is None else float(rate)), status
