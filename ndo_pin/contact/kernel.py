"""The cone fit of ``ndo_pin.contact.cone`` compiled (numba), fused with the Jacobian algebra.

Per sample s and joint j the weighted Jacobian's blocks are formed once (``blocks``): with
J_j = [A; B] (linear; angular rows, in joint j's frame, columns scaled by w = 1/σ),

    Avv = A Aᵀ, Avw = A Bᵀ, Aww = B Bᵀ, bv = A (w∘r), bw = B (w∘r), c = ‖w∘r‖².

A point p in joint j's frame has the weighted Jacobian A − [p]× B, so its H and b follow in
a few dozen flops whatever nv: H = Avv + Y + Yᵀ − [p]× Aww [p]×, Y = Avw [p]×,
b = bv − p × bw. The cone is then solved exactly (edges, faces, interior) per candidate.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["fit", "fit_points"]


@njit(cache=True)
def _skew(p):
    P = np.zeros((3, 3))
    P[0, 1], P[0, 2], P[1, 2] = -p[2], p[1], -p[0]
    P[1, 0], P[2, 0], P[2, 1] = p[2], -p[1], p[0]
    return P


@njit(cache=True)
def _quad(H, u, v):
    s = 0.0
    for i in range(3):
        for j in range(3):
            s += u[i] * H[i, j] * v[j]
    return s


@njit(cache=True)
def _solve_one(H, b, G, out_F):
    """The largest reduction g = c − χ² over the cone of edges G (m, 3); F into out_F."""
    m = G.shape[0]
    scale = max(H[0, 0] + H[1, 1] + H[2, 2], 1e-300)
    best = 0.0
    out_F[:] = 0.0
    q = np.empty(m)
    g = np.empty(m)
    for e in range(m):
        q[e] = _quad(H, G[e], G[e])
        g[e] = G[e, 0] * b[0] + G[e, 1] * b[1] + G[e, 2] * b[2]
        if g[e] > 0.0 and q[e] > 1e-12 * scale:
            gain = g[e] * g[e] / q[e]
            if gain > best:
                best = gain
                out_F[:] = (g[e] / q[e]) * G[e]
    for e in range(m):
        n = (e + 1) % m
        o = _quad(H, G[n], G[e])
        det = q[e] * q[n] - o * o
        if det <= 1e-9 * q[e] * q[n]:
            continue
        l1 = (q[n] * g[e] - o * g[n]) / det
        l2 = (q[e] * g[n] - o * g[e]) / det
        if l1 > 0.0 and l2 > 0.0:
            gain = l1 * g[e] + l2 * g[n]
            if gain > best:
                best = gain
                out_F[:] = l1 * G[e] + l2 * G[n]
    c0 = np.cross(H[1], H[2])
    det = H[0, 0] * c0[0] + H[0, 1] * c0[1] + H[0, 2] * c0[2]
    if det > 1e-9 * scale**3:
        c1, c2 = np.cross(H[2], H[0]), np.cross(H[0], H[1])
        F = (b[0] * c0 + b[1] * c1 + b[2] * c2) / det
        inside = True
        for e in range(m):
            n = (e + 1) % m
            if np.dot(np.cross(G[n], G[e]), F) < 0.0:
                inside = False
                break
        if inside:
            gain = b[0] * F[0] + b[1] * F[1] + b[2] * F[2]
            if gain > best:
                best = gain
                out_F[:] = F
    return best


@njit(cache=True)
def fit_points(Avv, Avw, Aww, bv, bw, c, joint, point, G, index):
    """χ² and F for the candidates ``index`` at every sample.

    Args:
        Avv, Avw, Aww: (S, nj, 3, 3) blocks per sample and joint (joint frames).
        bv, bw: (S, nj, 3).
        c: (S,) ‖w∘r‖² per sample.
        joint: (k,) the joint of each candidate (index into nj).
        point: (k, 3) candidates in their joint's frame [m].
        G: (k, m, 3) cone edges in the joint's frame.
        index: (n,) the candidates to fit.

    Returns:
        (χ² (S, n), F (S, n, 3) in the joint's frame [N]).
    """
    S, n = c.shape[0], index.shape[0]
    chi2 = np.empty((S, n))
    force = np.empty((S, n, 3))
    H = np.empty((3, 3))
    b = np.empty(3)
    F = np.empty(3)
    for i in range(n):
        k = index[i]
        j = joint[k]
        p = point[k]
        P = _skew(p)
        for s in range(S):
            Y = Avw[s, j] @ P
            H[:, :] = Avv[s, j] + Y + Y.T - P @ Aww[s, j] @ P
            w = bw[s, j]
            b[0] = bv[s, j, 0] - (p[1] * w[2] - p[2] * w[1])
            b[1] = bv[s, j, 1] - (p[2] * w[0] - p[0] * w[2])
            b[2] = bv[s, j, 2] - (p[0] * w[1] - p[1] * w[0])
            gain = _solve_one(H, b, G[k], F)
            chi2[s, i] = max(c[s] - gain, 0.0)
            force[s, i] = F
    return chi2, force


def fit(blocks: tuple, joint, point, G, index) -> tuple[np.ndarray, np.ndarray]:
    """``fit_points`` on C-contiguous float64 / int64 copies (one compiled signature)."""
    f = np.ascontiguousarray
    floats = [f(x, dtype=np.float64) for x in blocks]
    return fit_points(*floats, f(joint, dtype=np.int64), f(point, dtype=np.float64),
                      f(G, dtype=np.float64), f(index, dtype=np.int64))  # fmt: skip
