"""The stacked least-squares problem ‖W θ − y‖², kept as per-joint normal equations.

A log of N samples gives N·nv torque rows and p columns; only p × p numbers per joint are
kept (Gram matrix WⱼᵀWⱼ, Wⱼᵀyⱼ and yⱼᵀyⱼ for the rows of joint j), accumulated chunk by
chunk, so memory does not grow with the log and the RMS torque error of ANY θ per joint
follows from a quadratic form without going over the data again. The columns are scaled by
the parameter scales s before the products (unknowns of equal size, so the Gram matrix's
conditioning is that of the problem: κ² ≲ 1e10 keeps ~6 digits in its weakest direction).

``factor`` returns an R (k × p) with RᵀR = WᵀW and z with Rᵀz = Wᵀy, from the eigenvalue
decomposition of the scaled Gram matrix (directions with eigenvalue ≤ 1e-14·λ_max carry no
information and are dropped): the same objective as the R factor of a QR decomposition.
"""

from __future__ import annotations

import numpy as np

__all__ = ["NormalEquations"]


class NormalEquations:
    """Per-joint normal equations of τ = W θ, accumulated from chunks of rows.

    Args:
        nv: joints (rows come sample-major: row k·nv + j is joint j).
        scale: parameter scales s, (p,), > 0.
    """

    def __init__(self, nv: int, scale: np.ndarray) -> None:
        self._scale = np.asarray(scale, dtype=float)
        p = len(self._scale)
        self._gram = np.zeros((nv, p, p))
        self._moment = np.zeros((nv, p))
        self._energy = np.zeros(nv)
        self.samples = 0

    def add(self, W: np.ndarray, y: np.ndarray) -> None:
        """Add rows: W (n·nv, p), y (n·nv,) [N·m]."""
        nv, p = self._moment.shape
        # joint-major copies: contiguous rows make the products BLAS-fast
        Ws = np.ascontiguousarray((W * self._scale).reshape(-1, nv, p).transpose(1, 0, 2))
        ys = np.ascontiguousarray(y.reshape(-1, nv).T)
        for j in range(nv):
            self._gram[j] += Ws[j].T @ Ws[j]
            self._moment[j] += Ws[j].T @ ys[j]
            self._energy[j] += ys[j] @ ys[j]
        self.samples += ys.shape[1]

    @property
    def rows(self) -> int:
        """n, the torque rows added."""
        return self.samples * len(self._energy)

    def rms(self, theta: np.ndarray) -> np.ndarray:
        """RMS of W θ − y per joint over the rows added [N·m], (nv,)."""
        x = np.asarray(theta, dtype=float) / self._scale
        squares = np.einsum("p,jpq,q->j", x, self._gram, x) - 2 * self._moment @ x + self._energy
        return np.sqrt(np.maximum(squares, 0.0) / max(self.samples, 1))

    def factor(self) -> tuple[np.ndarray, np.ndarray]:
        """(R, z) with ‖R θ − z‖² = ‖W θ − y‖² − const, R (k, p) in unscaled θ."""
        gram, moment = self._gram.sum(axis=0), self._moment.sum(axis=0)
        eigenvalues, vectors = np.linalg.eigh(gram)
        keep = eigenvalues > 1e-14 * max(eigenvalues.max(), 1e-300)
        root = np.sqrt(eigenvalues[keep])
        R = (root[:, None] * vectors[:, keep].T) / self._scale
        z = (vectors[:, keep].T @ moment) / root
        return R, z
