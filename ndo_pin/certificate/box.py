"""h(q, q̇) = λ_max(Ṁ(q, q̇) − A, N) over the vertices of a velocity box, batched over q.

Ṁ(q, q̇) = Σᵢ q̇ᵢ Ṁ(q, eᵢ) with Ṁ(q, eᵢ) = ∂M/∂qᵢ (Pinocchio's Coriolis matrix C gives
Ṁ = C + Cᵀ). Whitening with N = L Lᵀ turns the pencil into an ordinary symmetric
eigenproblem, so many (q, vertex) pairs go to one stacked ``np.linalg.eigvalsh`` call.
"""

from __future__ import annotations

import itertools

import numpy as np
import pinocchio as pin

__all__ = ["VelocityBox"]

# Stacked eigenproblems per numpy call: bounds the temporary arrays to a few tens of MB.
_CHUNK = 1 << 15
_FD_STEP = 1e-7  # forward differences of Ṁ in q [rad]: error ~1e-7 relative


class VelocityBox:
    """Vertices of |q̇ᵢ| ≤ dq_maxᵢ and the eigenvalue h over them, for one model.

    Args:
        model: Pinocchio model (read only; the box owns its Data).
        dq_max: half-widths of the box [rad/s or m/s per coordinate], (nv,).
        seed: seed of the starting vertices of the local (ascent) velocity search.
    """

    def __init__(self, model: pin.Model, dq_max: np.ndarray, seed: int = 0) -> None:
        self.model, self.data = model, model.createData()
        self.dq_max = np.asarray(dq_max, dtype=float)
        nv = model.nv
        self.unit = np.eye(nv)
        self.n_vertices = 2**nv
        self._vertices = None
        self._rng = np.random.default_rng(seed)

    @property
    def vertices(self) -> np.ndarray:
        """All 2^nv vertices, (2^nv, nv); the first half has q̇₀ > 0, the second is its negative."""
        if self._vertices is None:
            half = np.array(
                [(1.0, *s) for s in itertools.product((1.0, -1.0), repeat=self.model.nv - 1)]
            )
            self._vertices = np.concatenate([half, -half]) * self.dq_max
        return self._vertices

    def terms(self, q: np.ndarray) -> np.ndarray:
        """Ṁ(q, eᵢ) = ∂M/∂qᵢ stacked over i [kg·m²/rad], (nv, nv, nv)."""
        model, data = self.model, self.data
        out = np.empty((model.nv, model.nv, model.nv))
        for i in range(model.nv):
            c = pin.computeCoriolisMatrix(model, data, q, self.unit[i])
            out[i] = c + c.T
        return out

    # -- batched over configurations, in whitened form -------------------------------------

    def exact(self, terms: np.ndarray, offset: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
        """max over every vertex of λ_max(Σ q̇ᵢ Tᵢ − A), per configuration.

        Args:
            terms: whitened Ṁ(q, eᵢ), (Q, nv, nv, nv).
            offset: whitened A, (Q, nv, nv); None for A = 0, where Ṁ(−q̇) = −Ṁ(q̇) lets half
                the vertices and both ends of the spectrum stand for all of them.

        Returns:
            (values (Q,), maximizing vertices (Q, nv)).
        """
        vertices = self.vertices
        half = offset is None
        if half:
            vertices = vertices[: len(vertices) // 2]
        count = len(vertices)
        values = np.empty(len(terms))
        best = np.empty((len(terms), self.model.nv))
        step = max(1, _CHUNK // count)
        for start in range(0, len(terms), step):
            block = terms[start : start + step]
            stacked = np.einsum("kv,qvij->qkij", vertices, block)
            if not half:
                stacked -= offset[start : start + step, None]
            eig = np.linalg.eigvalsh(stacked)
            top = eig[..., -1]
            sign = np.ones_like(top)
            if half:
                sign = np.where(-eig[..., 0] > top, -1.0, 1.0)
                top = np.maximum(top, -eig[..., 0])
            index = np.argmax(top, axis=1)
            rows = np.arange(len(block))
            values[start : start + step] = top[rows, index]
            best[start : start + step] = sign[rows, index, None] * vertices[index]
        return values, best

    def ascent(
        self, terms: np.ndarray, offset: np.ndarray | None, starts: np.ndarray, rounds: int = 4
    ) -> tuple[np.ndarray, np.ndarray]:
        """A local maximum over vertices: alternate u (top eigenvector) and q̇ = d·sign(uᵀTᵢu).

        Each step cannot decrease λ_max(Σ q̇ᵢ Tᵢ − A) (for fixed u the new q̇ maximizes the
        Rayleigh quotient), so every value returned is attained at a real vertex: a lower bound
        of the exact maximum, for screening many configurations cheaply.

        Args:
            terms, offset: as :meth:`exact`.
            starts: starting vertices, (Q, S, nv).
            rounds: most alternations.

        Returns:
            (values (Q,), vertices (Q, nv)), as :meth:`exact`.
        """
        v = np.array(starts, dtype=float)
        for _ in range(rounds):
            stacked = np.einsum("qsv,qvij->qsij", v, terms)
            if offset is not None:
                stacked -= offset[:, None]
            _, vectors = np.linalg.eigh(stacked)
            u = vectors[..., -1]
            g = np.einsum("qsi,qvij,qsj->qsv", u, terms, u)
            new = np.where(g >= 0.0, 1.0, -1.0) * self.dq_max
            if np.array_equal(new, v):
                break
            v = new
        stacked = np.einsum("qsv,qvij->qsij", v, terms)
        if offset is not None:
            stacked -= offset[:, None]
        top = np.linalg.eigvalsh(stacked)[..., -1]
        index = np.argmax(top, axis=1)
        rows = np.arange(len(terms))
        return top[rows, index], v[rows, index]

    def random_vertices(self, shape: tuple[int, ...]) -> np.ndarray:
        """Seeded random vertices, (*shape, nv)."""
        return self._rng.choice([-1.0, 1.0], size=(*shape, self.model.nv)) * self.dq_max

    # -- one configuration, one vertex: value and gradient in q -----------------------------

    def pencil(
        self, q: np.ndarray, dq: np.ndarray, offset: np.ndarray, metric: np.ndarray | None
    ) -> tuple[float, np.ndarray, np.ndarray]:
        """h = λ_max(Ṁ(q, q̇) − A, N), its N-normalized eigenvector x (xᵀ N x = 1), and C(q, q̇).

        ``metric`` None means N = M(q).
        """
        n_matrix = pin.crba(self.model, self.data, q) if metric is None else metric
        inverse = np.linalg.inv(np.linalg.cholesky(n_matrix))
        c = pin.computeCoriolisMatrix(self.model, self.data, q, dq)
        w, u = np.linalg.eigh(inverse @ (c + c.T - offset) @ inverse.T)
        return float(w[-1]), inverse.T @ u[:, -1], c

    def gradient(
        self,
        q: np.ndarray,
        dq: np.ndarray,
        x: np.ndarray,
        h: float,
        coriolis: np.ndarray,
        mass_metric: bool,
    ) -> np.ndarray:
        """∂h/∂q in the tangent space [per rad], (nv,), for a simple eigenvalue.

        ∂h = xᵀ(∂Ṁ(q, q̇) − h ∂N)x with x N-normalized (A is constant). xᵀ ∂Ṁ x comes from
        forward differences of Pinocchio's C(q, q̇) = ``coriolis`` at the fixed q̇ (no
        second-order derivatives of M are bound in Python; the ascent needs a direction, not
        digits); ∂M/∂qₖ = Ṁ(q, eₖ) is exact.
        """
        model, data = self.model, self.data
        out = np.empty(model.nv)
        base = x @ coriolis @ x
        for k in range(model.nv):
            moved = pin.integrate(model, q, _FD_STEP * self.unit[k])
            # xᵀ Ṁ x = 2 xᵀ C x
            out[k] = 2.0 * (x @ pin.computeCoriolisMatrix(model, data, moved, dq) @ x - base)
            out[k] /= _FD_STEP
            if mass_metric:
                unit = pin.computeCoriolisMatrix(model, data, q, self.unit[k])
                out[k] -= 2.0 * h * (x @ unit @ x)
        return out
