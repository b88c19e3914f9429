"""The cone fit of ``ndo_pin.contact.cone`` compiled (numba), fused with the Jacobian algebra.

Per sample s and joint j the weighted Jacobian's blocks are formed once (``blocks``): with
J_j = [A; B] (linear; angular rows, in joint j's frame, columns scaled by w = 1/σ),

    Avv = A Aᵀ, Avw = A Bᵀ, Aww = B Bᵀ, bv = A (w∘r), bw = B (w∘r), c = ‖w∘r‖²,

held as JJ = J_j J_jᵀ (6×6) and Jr = J_j (w∘r) (6,).

A point p in joint j's frame has the weighted Jacobian A − [p]× B, so its H and b follow in
a few dozen flops whatever nv: H = Avv + Y + Yᵀ − [p]× Aww [p]×, Y = Avw [p]×,
b = bv − p × bw. The cone is then solved exactly (edges, faces, interior) per candidate. A
ridge ‖F‖²/F₀² (a prior on the force's size, F₀ = ``fit.FORCE_SCALE``) is added to H.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["blocks", "fit", "fit_points"]


@njit(cache=True)
def _quad(H, u, v):
    s = 0.0
    for i in range(3):
        s += u[i] * (H[i, 0] * v[0] + H[i, 1] * v[1] + H[i, 2] * v[2])
    return s


@njit(cache=True)
def _cross_dot(u, v, x):
    """(u × v) · x"""
    return ((u[1] * v[2] - u[2] * v[1]) * x[0] + (u[2] * v[0] - u[0] * v[2]) * x[1]
            + (u[0] * v[1] - u[1] * v[0]) * x[2])  # fmt: skip


@njit(cache=True)
def _solve_one(H, b, G, q, g, F, out_F):
    """The largest reduction c − χ² over the cone of edges G (m, 3); its force into out_F.
    q, g (m,) and F (3,) are work space."""
    m = G.shape[0]
    scale = max(H[0, 0] + H[1, 1] + H[2, 2], 1e-300)
    best = 0.0
    out_F[0] = out_F[1] = out_F[2] = 0.0
    for e in range(m):
        q[e] = _quad(H, G[e], G[e])
        g[e] = G[e, 0] * b[0] + G[e, 1] * b[1] + G[e, 2] * b[2]
        if g[e] > 0.0 and q[e] > 1e-12 * scale:
            gain = g[e] * g[e] / q[e]
            if gain > best:
                best = gain
                lam = g[e] / q[e]
                for i in range(3):
                    out_F[i] = lam * G[e, i]
    for e in range(m):
        n = e + 1 if e + 1 < m else 0
        if g[e] <= 0.0 and g[n] <= 0.0:
            continue  # a face gains only where an edge's gradient points into it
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
                for i in range(3):
                    out_F[i] = l1 * G[e, i] + l2 * G[n, i]
    # the interior: H F = b by the rows' cross products
    c00 = H[1, 1] * H[2, 2] - H[1, 2] * H[2, 1]
    c01 = H[1, 2] * H[2, 0] - H[1, 0] * H[2, 2]
    c02 = H[1, 0] * H[2, 1] - H[1, 1] * H[2, 0]
    det = H[0, 0] * c00 + H[0, 1] * c01 + H[0, 2] * c02
    if det > 1e-9 * scale * scale * scale:
        c10 = H[2, 1] * H[0, 2] - H[2, 2] * H[0, 1]
        c11 = H[2, 2] * H[0, 0] - H[2, 0] * H[0, 2]
        c12 = H[2, 0] * H[0, 1] - H[2, 1] * H[0, 0]
        c20 = H[0, 1] * H[1, 2] - H[0, 2] * H[1, 1]
        c21 = H[0, 2] * H[1, 0] - H[0, 0] * H[1, 2]
        c22 = H[0, 0] * H[1, 1] - H[0, 1] * H[1, 0]
        F[0] = (b[0] * c00 + b[1] * c10 + b[2] * c20) / det
        F[1] = (b[0] * c01 + b[1] * c11 + b[2] * c21) / det
        F[2] = (b[0] * c02 + b[1] * c12 + b[2] * c22) / det
        gain = b[0] * F[0] + b[1] * F[1] + b[2] * F[2]
        if gain > best:
            inside = True
            for e in range(m):
                n = e + 1 if e + 1 < m else 0
                if _cross_dot(G[n], G[e], F) < 0.0:
                    inside = False
                    break
            if inside:
                best = gain
                out_F[0], out_F[1], out_F[2] = F[0], F[1], F[2]
    return best


@njit(cache=True)
def fit_points(JJ, Jr, c, joint, point, G, index, ridge):
    """χ² and F for the candidates ``index`` at every sample.

    Args:
        JJ: (S, nj, 6, 6) the blocks per sample and joint (joint frames):
            [[Avv, Avw], [Avwᵀ, Aww]] = J W² Jᵀ.
        Jr: (S, nj, 6) [bv; bw] = J W² r.
        c: (S,) ‖w∘r‖² per sample.
        joint: (k,) the joint of each candidate (index into nj).
        point: (k, 3) candidates in their joint's frame [m].
        G: (k, m, 3) cone edges in the joint's frame.
        index: (n,) the candidates to fit.
        ridge: a prior on the force, ‖F‖²·ridge added to χ² [1/N²].

    Returns:
        (χ² (S, n), F (S, n, 3) in the joint's frame [N]).
    """
    S, n, m = c.shape[0], index.shape[0], G.shape[1]
    chi2 = np.empty((S, n))
    force = np.empty((S, n, 3))
    H = np.empty((3, 3))
    Y = np.empty((3, 3))
    Z = np.empty((3, 3))
    P = np.zeros((3, 3))
    b = np.empty(3)
    F = np.empty(3)
    q = np.empty(m)
    g = np.empty(m)
    for i in range(n):
        k = index[i]
        j = joint[k]
        p0, p1, p2 = point[k, 0], point[k, 1], point[k, 2]
        P[0, 1], P[0, 2], P[1, 2] = -p2, p1, -p0
        P[1, 0], P[2, 0], P[2, 1] = p2, -p1, p0
        for s in range(S):
            K = JJ[s, j]
            for u in range(3):  # Y = Avw P, Z = Aww P
                for v in range(3):
                    Y[u, v] = K[u, 3] * P[0, v] + K[u, 4] * P[1, v] + K[u, 5] * P[2, v]
                    Z[u, v] = K[u + 3, 3] * P[0, v] + K[u + 3, 4] * P[1, v] + K[u + 3, 5] * P[2, v]
            for u in range(3):  # H = Avv + Y + Yᵀ − P Z
                for v in range(3):
                    PZ = P[u, 0] * Z[0, v] + P[u, 1] * Z[1, v] + P[u, 2] * Z[2, v]
                    H[u, v] = K[u, v] + Y[u, v] + Y[v, u] - PZ
                H[u, u] += ridge
            w0, w1, w2 = Jr[s, j, 3], Jr[s, j, 4], Jr[s, j, 5]
            b[0] = Jr[s, j, 0] - (p1 * w2 - p2 * w1)
            b[1] = Jr[s, j, 1] - (p2 * w0 - p0 * w2)
            b[2] = Jr[s, j, 2] - (p0 * w1 - p1 * w0)
            gain = _solve_one(H, b, G[k], q, g, F, force[s, i])
            chi2[s, i] = max(c[s] - gain, 0.0)
    return chi2, force


def blocks(J: np.ndarray, wr: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(JJ, Jr, c) of weighted Jacobians J (S, nj, 6, nv) and weighted residuals wr (S, nv)."""
    return J @ J.swapaxes(-1, -2), (J @ wr[:, None, :, None])[..., 0], np.sum(wr * wr, axis=1)


def fit(blocks: tuple, joint, point, G, index, ridge=0.0) -> tuple[np.ndarray, np.ndarray]:
    """``fit_points`` on C-contiguous float64 / int64 copies (one compiled signature)."""
    f = np.ascontiguousarray
    floats = [f(x, dtype=np.float64) for x in blocks]
    return fit_points(*floats, f(joint, dtype=np.int64), f(point, dtype=np.float64),
                      f(G, dtype=np.float64), f(index, dtype=np.int64), float(ridge))  # fmt: skip
