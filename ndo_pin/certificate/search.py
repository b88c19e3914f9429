"""sup over q and the velocity box of h(q, q̇) = λ_max(Ṁ(q, q̇) − A, N): sample, then refine.

1. Every sampled configuration is evaluated over the box: at every vertex when the stacked
   eigenproblems fit ``exact_budget``, else by the vertex ascent of
   :meth:`VelocityBox.ascent` (values attained at real vertices, so still lower bounds).
2. The ``n_refine`` worst configurations are refined by gradient ascent at a fixed vertex with the
   eigenvalue's gradient (∂h = xᵀ ∂(Ṁ − hN) x, :meth:`VelocityBox.gradient`), then every
   vertex is evaluated at the refined point; if another vertex wins, refine again from it.

The supremum reported is the largest value attained; the caller adds a margin.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pinocchio as pin

from ndo_pin.certificate.box import VelocityBox

__all__ = ["SearchResult", "maximize", "norm_bound", "whitened"]


class SearchResult(NamedTuple):
    """Largest h found.

    Attributes:
        value: the largest h attained at a searched point [unit of h].
        q: its configuration, (nq,).
        dq: its velocity, a box vertex, (nv,).
        exact_screen: True when every vertex was evaluated at every sampled configuration.
        n_evaluated: configurations evaluated over the box (samples plus refinement steps).
        sample_vertices: the maximizing vertex found at each sampled configuration, (Q, nv).
    """

    value: float
    q: np.ndarray
    dq: np.ndarray
    exact_screen: bool
    n_evaluated: int
    sample_vertices: np.ndarray


def whitened(terms, masses, offset, metric):
    """(terms, offset) in the basis where N = I: L⁻¹ T L⁻ᵀ with N = L Lᵀ.

    Args:
        terms: Ṁ(q, eᵢ) per configuration, (Q, nv, nv, nv).
        masses: M(q) per configuration [kg·m²], (Q, nv, nv).
        offset: A, (nv, nv), or None.
        metric: a constant N, (nv, nv), or None for N = M(q) per configuration.

    Returns:
        (whitened terms (Q, nv, nv, nv), whitened offset (Q, nv, nv) or None).
    """
    if metric is None:
        inverse = np.linalg.inv(np.linalg.cholesky(masses))
        white = inverse[:, None] @ terms @ np.swapaxes(inverse, 1, 2)[:, None]
        off = None if offset is None else inverse @ offset @ np.swapaxes(inverse, 1, 2)
        return white, off
    w, v = np.linalg.eigh(metric)
    root = v @ np.diag(w**-0.5) @ v.T
    white = root @ terms @ root
    off = (
        None
        if offset is None
        else np.broadcast_to(root @ offset @ root, (len(terms), *offset.shape))
    )
    return white, off


def _ascend(fun, x0, lower, upper, iterations=12, tolerance=1e-6):
    """Projected gradient ascent with Barzilai–Borwein steps and backtracking, (x, f, calls).

    A few lines instead of scipy's L-BFGS-B: the problems are tiny (nv ≤ ~12), and L-BFGS-B's
    per-iteration overhead dominated the whole certificate.
    """
    x = np.array(x0, dtype=float)
    f, g = fun(x)
    calls, step = 1, 0.05 / max(float(np.linalg.norm(g)), 1e-12)
    for _ in range(iterations):
        while True:
            trial = np.clip(x + step * g, lower, upper)
            moved = trial - x
            if not np.any(moved):
                return x, f, calls
            f_trial, g_trial = fun(trial)
            calls += 1
            if f_trial >= f + 1e-4 * float(g @ moved):
                break
            step *= 0.25
            if step * np.linalg.norm(g) < 1e-9:
                return x, f, calls
        y = g_trial - g
        curvature = -float(moved @ y)
        done = f_trial - f <= tolerance * max(abs(f), 1.0)
        x, f, g = trial, f_trial, g_trial
        if done:
            break
        step = float(moved @ moved) / curvature if curvature > 0 else 4.0 * step
    return x, f, calls


def maximize(
    box: VelocityBox,
    configurations: list[np.ndarray],
    masses: np.ndarray,
    terms: np.ndarray,
    offset: np.ndarray | None,
    metric: np.ndarray | None,
    *,
    bounds: tuple[np.ndarray, np.ndarray],
    n_refine: int = 8,
    hint: np.ndarray | None = None,
    exact_budget: int = 1 << 14,
    n_starts: int = 2,
) -> SearchResult:
    """The largest h(q, q̇) over the configurations and the velocity box, refined locally.

    Args:
        box: the velocity box.
        configurations: sampled q, each (nq,).
        masses: M(q) at each configuration [kg·m²], (Q, nv, nv).
        terms: Ṁ(q, eᵢ) at each configuration, (Q, nv, nv, nv).
        offset: A [same unit as Ṁ], (nv, nv), or None for A = 0.
        metric: a constant N, (nv, nv), or None for N = M(q).
        bounds: (lower, upper) joint limits used to clip refined points [rad], each (nq,).
        n_refine: worst configurations refined.
        hint: vertices likely to be worst at each configuration, (Q, nv): extra ascent starts
            (and their negatives).
        exact_budget: largest number of stacked eigenproblems for the exhaustive screen.
        n_starts: random ascent starts per configuration (one besides a hint).

    Returns:
        A :class:`SearchResult`.
    """
    model = box.model
    white, off = whitened(terms, masses, offset, metric)
    n_vertices = box.n_vertices // (2 if offset is None else 1)
    exact_screen = len(configurations) * n_vertices <= exact_budget
    if exact_screen:
        values, vertices = box.exact(white, off)
    else:
        starts = box.random_vertices((len(configurations), n_starts if hint is None else 1))
        if hint is not None:  # the threshold's worst vertices: good starts for the rate
            starts = np.concatenate([hint[:, None], -hint[:, None], starts], axis=1)
        values, vertices = box.ascent(white, off, starts)
    a_matrix = np.zeros((model.nv, model.nv)) if offset is None else offset
    worst = int(values.argmax())
    best = [float(values[worst]), configurations[worst], vertices[worst]]
    evaluated = len(configurations)
    lower, upper = bounds
    vector_space = model.nq == model.nv
    reach = 0.1 * (upper - lower) if vector_space else np.full(model.nv, np.inf)

    def exact_at(q):
        mass = pin.crba(model, box.data, q)[None]
        w, o = whitened(box.terms(q)[None], mass, offset, metric)
        value, vertex = box.exact(w, o)
        return float(value[0]), vertex[0]

    for index in np.argsort(values)[::-1][:n_refine]:
        start = configurations[int(index)]
        value, vertex = (float(values[index]), vertices[index]) if exact_screen else exact_at(start)
        for _ in range(3):

            def objective(delta, start=start, vertex=vertex):
                q = pin.integrate(model, start, delta)
                h, x, c = box.pencil(q, vertex, a_matrix, metric)
                return h, box.gradient(q, vertex, x, h, c, metric is None)

            low, high = -reach, reach
            if vector_space:  # stay inside the joint limits
                low, high = np.maximum(low, lower - start), np.minimum(high, upper - start)
            delta, _, calls = _ascend(objective, np.zeros(model.nv), low, high)
            evaluated += calls + 1
            candidate = pin.integrate(model, start, delta)
            new_value, new_vertex = exact_at(candidate)
            if new_value <= value:
                break
            start, value = candidate, new_value
            if np.array_equal(new_vertex, vertex):
                break
            vertex = new_vertex  # another vertex wins at the refined point: refine at it
        if value > best[0]:
            best = [value, start, vertex]
    return SearchResult(
        float(best[0]),
        np.asarray(best[1], dtype=float),
        np.asarray(best[2]),
        exact_screen,
        evaluated,
        vertices,
    )


def norm_bound(
    box: VelocityBox,
    configurations: list[np.ndarray],
    masses: np.ndarray,
    terms: np.ndarray,
    offset: np.ndarray | None,
    metric: np.ndarray | None,
) -> SearchResult:
    """An upper bound of h per configuration, without vertices: for models too large to enumerate.

    λ_max(Σ q̇ᵢ Tᵢ − A) ≤ Σ dq_maxᵢ ‖Tᵢ‖₂ − λ_min(A) (triangle inequality, whitened), so the
    supremum over the sample of this bound is sound up to what the sample misses, and more
    conservative than the exact vertex maximum.
    """
    white, off = whitened(terms, masses, offset, metric)
    values = np.linalg.norm(white, ord=2, axis=(2, 3)) @ box.dq_max
    if off is not None:
        values = values - np.linalg.eigvalsh(off)[:, 0]
    worst = int(values.argmax())
    nan = np.full(box.model.nv, np.nan)
    return SearchResult(
        float(values[worst]), configurations[worst], nan, False, len(values), np.zeros((0, 0))
    )
