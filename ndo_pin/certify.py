"""Stability certificate of the NDO: the correct condition Y + Yᵀ − Ṁ(q, q̇) ≻ 0.

With z = Y⁻¹ e and V = zᵀ M(q) z, the error dynamics ė = −Y M⁻¹ e give
V̇ = −zᵀ (Y + Yᵀ − Ṁ(q, q̇)) z (``math.md``; Ṁ = C + Cᵀ). For a gain shape Y₀ scaled by s,
stability over an operating set holds when s > s* = sup λ_max(B⁻¹ Ṁ(q, q̇)), B = Y₀ + Y₀ᵀ, a
generalized eigenvalue. For the paper's shape Y₀ = X, B = I + 𝟙𝟙ᵀ ≻ 0 for every nv.

How the supremum is bounded:

* q̇: Ṁ is linear in q̇ and λ_max is convex, so over the box |q̇ᵢ| ≤ dq_maxᵢ the maximum is at
  a vertex; Ṁ(−q̇) = −Ṁ(q̇) halves them. Up to ``max_vertex_dof`` velocity coordinates every
  vertex is evaluated (exact in q̇); beyond, the triangle inequality
  λ_max(Σ q̇ᵢ Tᵢ) ≤ Σ dq_maxᵢ ‖Tᵢ‖₂ bounds it (sound, but more conservative).
* q: a scrambled Sobol sample inside the joint limits, then local refinement (L-BFGS-B in
  the tangent space) from the worst points, then a relative ``margin`` for what the search
  can miss. The tests check on independent dense samples that nothing exceeds ``c_min``.

The paper's own bound (22) rests on strict diagonal dominance of the matrix in (21), whose
middle row has |−c| + |−c| = 2c, equal to its diagonal, so the argument fails even at
q̇ = 0; ``eq22_bound`` evaluates (22) for comparison only.
"""

from __future__ import annotations

import itertools
import numbers
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike
from scipy.optimize import minimize
from scipy.stats import qmc

from ndo_pin.checks import finite_number, real_array
from ndo_pin.errors import InvalidInputError
from ndo_pin.models.source import as_model
from ndo_pin.observers.gains import gain_matrix, lower_triangular_ones

__all__ = ["Certificate", "certify"]


@dataclass(frozen=True)
class Certificate:
    """Result of :func:`certify`.

    Attributes:
        c_min: smallest certified scale of the gain shape (the paper's c for a scalar gain;
            the multiple of Y for a matrix gain), margin included [same unit as the gain].
        stable: whether the given gain exceeds ``c_min``.
        scale: the given gain's scale (c, or 1 for a matrix gain).
        decay_rate: guaranteed exponential decay rate of ‖z‖ = ‖Y⁻¹ e‖ at the given gain
            [1/s]; ‖e(t)‖ ≤ κ e^(−rate·t) ‖e(0)‖ with κ = cond(Y)·sqrt(m_max/m_min); 0.0 when
            not stable.
        c_found: largest value of λ_max(B⁻¹ Ṁ) actually attained at a searched point, a lower
            bound of the true threshold (the gap to ``c_min`` is the conservatism).
        worst_q: configuration of ``c_found`` [rad], (nq,).
        worst_dq: velocity (a box vertex) of ``c_found`` [rad/s], (nv,).
        margin: relative margin added to the search's supremum.
        exact_in_velocity: True when every box vertex was evaluated (False: norm bound).
        mass_eigenvalue_bounds: (min, max) eigenvalue of M(q) over the search [kg·m²], with
            the margin applied, used for ``decay_rate``.
        n_configurations: number of configurations evaluated.
    """

    c_min: float
    stable: bool
    scale: float
    decay_rate: float
    c_found: float
    worst_q: np.ndarray
    worst_dq: np.ndarray
    margin: float
    exact_in_velocity: bool
    mass_eigenvalue_bounds: tuple[float, float]
    n_configurations: int


def _shape_and_scale(nv: int, gain: float | ArrayLike) -> tuple[np.ndarray, float]:
    if np.ndim(gain) == 0:
        gain_matrix(nv, gain)  # validates
        return lower_triangular_ones(nv), float(gain)
    return gain_matrix(nv, gain), 1.0


class _Evaluator:
    """λ_max(B⁻¹ Ṁ(q, ·)) over the velocity box at one q, for a fixed whitening W = B^(-1/2)."""

    def __init__(self, model, shape, dq_max, max_vertex_dof):
        self.model, self.data = model, model.createData()
        eigenvalues, vectors = np.linalg.eigh(shape + shape.T)
        self.whiten = vectors @ np.diag(eigenvalues**-0.5) @ vectors.T
        self.b_min = float(eigenvalues[0])
        self.dq_max = dq_max
        nv = model.nv
        self.exact = nv <= max_vertex_dof
        if self.exact:
            signs = np.array([(1.0, *s) for s in itertools.product((1.0, -1.0), repeat=nv - 1)])
            self.vertices = signs * dq_max
        self.unit = np.eye(nv)

    def terms(self, q):
        """Tᵢ = W Ṁ(q, eᵢ) W, (nv, nv, nv): Ṁ is linear in q̇."""
        model, data = self.model, self.data
        out = np.empty((model.nv, model.nv, model.nv))
        for i in range(model.nv):
            coriolis = pin.computeCoriolisMatrix(model, data, q, self.unit[i])
            out[i] = self.whiten @ (coriolis + coriolis.T) @ self.whiten
        return out

    def value(self, q):
        """(sup over the box of λ_max, the maximizing vertex or None)."""
        terms = self.terms(q)
        if not self.exact:
            norms = np.linalg.norm(terms, ord=2, axis=(1, 2))
            return float(norms @ self.dq_max), None
        stacked = np.einsum("vi,ijk->vjk", self.vertices, terms)
        top = np.linalg.eigvalsh(stacked)[:, -1]
        best = int(np.argmax(top))
        return float(top[best]), self.vertices[best]


def _bounds(model):
    lower = np.where(np.isfinite(model.lowerPositionLimit), model.lowerPositionLimit, -np.pi)
    upper = np.where(np.isfinite(model.upperPositionLimit), model.upperPositionLimit, np.pi)
    return np.maximum(lower, -np.pi), np.maximum(np.minimum(upper, np.pi), lower)


def certify(
    model: pin.Model | str,
    gain: float | ArrayLike = 50.0,
    dq_max: ArrayLike = 1.0,
    *,
    n_samples: int = 1024,
    n_refine: int = 8,
    margin: float = 0.02,
    max_vertex_dof: int = 12,
    seed: int = 0,
) -> Certificate:
    """Certify the NDO's error decay over |q̇ᵢ| ≤ dq_maxᵢ and q within the joint limits.

    Args:
        model: nominal Pinocchio model, or anything :func:`ndo_pin.load_model` accepts.
        gain: the observer's gain: a scalar c (the paper's shape c·X) or an (nv, nv) matrix Y
            (its multiples are certified).
        dq_max: velocity bound per coordinate [rad/s], scalar or (nv,), > 0.
        n_samples: Sobol configurations searched (rounded up to a power of two).
        n_refine: worst samples refined by local optimisation.
        margin: relative margin added to the supremum found, for what the search misses.
        max_vertex_dof: evaluate every velocity-box vertex up to this nv; above, a norm bound.
        seed: seed of the scrambled Sobol sample.

    Returns:
        A :class:`Certificate`.

    Raises:
        InvalidInputError: dq_max not positive / finite / of shape (nv,), margin not a finite
            number >= 0, or n_samples, n_refine, max_vertex_dof, seed not integers in range.
        GainError: the gain is invalid.
    """
    model = as_model(model)
    nv = model.nv
    dq_max = real_array("dq_max", dq_max)
    if dq_max.ndim == 0:
        dq_max = np.full(nv, float(dq_max))
    if dq_max.shape != (nv,) or not np.all(np.isfinite(dq_max)) or np.any(dq_max <= 0):
        raise InvalidInputError(
            f"expected dq_max as a positive finite scalar or shape ({nv},), got {dq_max!r}"
        )
    margin = finite_number("margin", margin)
    if margin < 0:
        raise InvalidInputError(f"expected a margin >= 0, got {margin!r}")
    for name, value, low in (
        ("n_samples", n_samples, 1),
        ("n_refine", n_refine, 0),
        ("max_vertex_dof", max_vertex_dof, 1),
        ("seed", seed, 0),
    ):
        if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < low:
            raise InvalidInputError(f"expected {name} as an integer >= {low}, got {value!r:.80}")
    shape, scale = _shape_and_scale(nv, gain)
    evaluator = _Evaluator(model, shape, dq_max, max_vertex_dof)
    lower, upper = _bounds(model)
    sampler = qmc.Sobol(d=model.nq, scramble=True, seed=seed)
    points = lower + sampler.random_base2(int(np.ceil(np.log2(max(n_samples, 2))))) * (
        upper - lower
    )
    configurations = [pin.normalize(model, p) for p in points]
    values = np.array([evaluator.value(q)[0] for q in configurations])
    mass_eigs = [np.linalg.eigvalsh(pin.crba(model, evaluator.data, q)) for q in configurations]
    best_value, best_q = float(values.max()), configurations[int(values.argmax())]
    for index in np.argsort(values)[::-1][:n_refine]:
        start = configurations[int(index)]

        def objective(delta, start=start):
            return -evaluator.value(pin.integrate(model, start, delta))[0]

        span = upper - lower
        result = minimize(
            objective,
            np.zeros(nv),
            method="L-BFGS-B",
            bounds=[(-0.1 * s, 0.1 * s) for s in span[:nv]] if model.nq == nv else None,
            options={"maxiter": 60},
        )
        candidate = pin.integrate(model, start, result.x)
        if model.nq == nv:
            candidate = np.clip(candidate, lower, upper)
        value = evaluator.value(candidate)[0]
        if value > best_value:
            best_value, best_q = value, candidate
    _, worst_dq = evaluator.value(best_q)
    c_min = max(best_value, 0.0) * (1.0 + margin)
    m_low = min(float(e[0]) for e in mass_eigs) / (1.0 + margin)
    m_high = max(float(e[-1]) for e in mass_eigs) * (1.0 + margin)
    stable = scale > c_min
    # s·B − Ṁ ⪰ (s − c_min)·λ_min(B)·I, and V ≤ m_high‖z‖², so ‖z‖ decays at this rate.
    rate = (scale - c_min) * evaluator.b_min / (2.0 * m_high) if stable else 0.0
    return Certificate(
        c_min=float(c_min),
        stable=bool(stable),
        scale=scale,
        decay_rate=float(rate),
        c_found=best_value,
        worst_q=np.asarray(best_q, dtype=float),
        worst_dq=np.full(nv, np.nan) if worst_dq is None else np.asarray(worst_dq),
        margin=float(margin),
        exact_in_velocity=evaluator.exact,
        mass_eigenvalue_bounds=(m_low, m_high),
        n_configurations=len(configurations) + n_refine,
    )
