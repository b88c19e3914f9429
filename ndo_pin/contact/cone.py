"""The best push inside a friction cone for many candidate points at once, exactly.

For one candidate the weighted misfit of a force F is

    χ²(F) = ‖W (J_pᵀ F − r)‖² = c − 2 bᵀF + Fᵀ H F,   H = J_p W² J_pᵀ, b = J_p W² r, c = ‖W r‖²,

with F = Σ λ_k g_k, λ ≥ 0, g_k the m edges of a polyhedral cone about the inward normal.
The minimum of a convex quadratic over a polyhedral cone lies in the relative interior of
one of its faces, where it is the minimum over that face's span: so the exact solution is the
best feasible one among the interior (3×3 solve), the m two-edge faces (2×2 solves) and the
m edges (closed form), and F = 0. Every step is a batched array operation over candidates;
the result equals ``scipy.optimize.nnls`` on W J_pᵀ G (tests/test_contact_cone.py).
"""

from __future__ import annotations

import numpy as np

__all__ = ["EDGES", "cone_edges", "solve_cone"]

EDGES = 8  # edges of the polyhedral friction cone


def cone_edges(normal: np.ndarray, mu: float, edges: int = EDGES) -> np.ndarray:
    """Unit edge directions (k, m, 3) of the cone of half-angle atan(mu) about −normal.

    Args:
        normal: (k, 3) outward unit normals.
        mu: friction coefficient (> 0).
        edges: m, the number of edges (>= 3).
    """
    normal = np.asarray(normal, dtype=float)
    helper = np.where(np.abs(normal[:, :1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    t1 = np.cross(normal, helper)
    t1 /= np.linalg.norm(t1, axis=1, keepdims=True)
    t2 = np.cross(normal, t1)
    angle = 2.0 * np.pi * np.arange(edges) / edges
    g = (-normal[:, None, :] + mu * (np.cos(angle)[None, :, None] * t1[:, None, :]
                                     + np.sin(angle)[None, :, None] * t2[:, None, :]))  # fmt: skip
    return g / np.sqrt(1.0 + mu * mu)


def _inverse_times(H: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """H⁻¹ b (k, 3) from the rows' cross products, and det H (k,)."""
    r0, r1, r2 = H[:, 0], H[:, 1], H[:, 2]
    c0, c1, c2 = np.cross(r1, r2), np.cross(r2, r0), np.cross(r0, r1)
    det = np.einsum("ki,ki->k", r0, c0)
    safe = np.where(np.abs(det) > 0, det, 1.0)
    F = (b[:, :1] * c0 + b[:, 1:2] * c1 + b[:, 2:] * c2) / safe[:, None]
    return F, det


def solve_cone(
    H: np.ndarray, b: np.ndarray, c: np.ndarray, G: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """min over F in cone(G) of c − 2 bᵀF + FᵀHF, for k candidates.

    Args:
        H: (k, 3, 3) symmetric positive semidefinite.
        b: (k, 3).
        c: (k,) (or a scalar).
        G: (k, m, 3) the cone's edges, in order around the axis.

    Returns:
        (χ² (k,), F (k, 3)): the least misfit (>= 0 up to rounding) and its force.
    """
    k, m = G.shape[0], G.shape[1]
    c = np.broadcast_to(np.asarray(c, dtype=float), (k,))
    HG = np.einsum("kij,kmj->kmi", H, G)
    q = np.einsum("kmi,kmi->km", G, HG)  # g_kᵀ H g_k
    g = np.einsum("kmi,ki->km", G, b)  # g_kᵀ b
    scale = np.maximum(np.einsum("kii->k", H), 1e-300)
    tiny = 1e-12 * scale
    # edges: λ = g/q where g > 0 (F = 0 otherwise)
    positive = (g > 0) & (q > tiny[:, None])
    gain = np.where(positive, g * g / np.where(positive, q, 1.0), 0.0)
    best_edge = np.argmax(gain, axis=1)
    rows = np.arange(k)
    best_gain = gain[rows, best_edge]
    lam = np.where(positive[rows, best_edge], g[rows, best_edge] / q[rows, best_edge], 0.0)
    F = lam[:, None] * G[rows, best_edge]
    # faces: edges j and j + 1, a 2×2 system each
    nxt = np.roll(np.arange(m), -1)
    o = np.einsum("kmi,kmi->km", G[:, nxt], HG)  # g_{j+1}ᵀ H g_j
    a, d, g1, g2 = q, q[:, nxt], g, g[:, nxt]
    det = a * d - o * o
    ok = det > 1e-9 * a * d
    safe = np.where(ok, det, 1.0)
    l1, l2 = (d * g1 - o * g2) / safe, (a * g2 - o * g1) / safe
    ok &= (l1 > 0) & (l2 > 0)
    face_gain = np.where(ok, l1 * g1 + l2 * g2, -np.inf)
    best_face = np.argmax(face_gain, axis=1)
    fg = face_gain[rows, best_face]
    better = fg > best_gain
    if better.any():
        j, jn = best_face[better], nxt[best_face[better]]
        rb = rows[better]
        F[better] = l1[rb, j, None] * G[rb, j] + l2[rb, j, None] * G[rb, jn]
        best_gain = np.where(better, fg, best_gain)
    # interior: the unconstrained minimum, if H is regular and it lies inside every face
    Fi, detH = _inverse_times(H, b)
    inward = np.cross(G[:, nxt], G)  # face normals pointing into the cone (edges in order)
    regular = detH > 1e-9 * scale**3
    inside = regular & np.all(np.einsum("kmi,ki->km", inward, Fi) >= 0, axis=1)
    interior_gain = np.where(inside, np.einsum("ki,ki->k", b, Fi), -np.inf)
    better = interior_gain > best_gain
    F[better] = Fi[better]
    best_gain = np.where(better, interior_gain, best_gain)
    return np.maximum(c - best_gain, 0.0), F
