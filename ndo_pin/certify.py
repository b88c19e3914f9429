"""Stability certificate of the NDO: the correct condition Y + Yᵀ − Ṁ(q, q̇) ≻ 0, and its rate.

With z = Y⁻¹ e and V = zᵀ M(q) z, the error dynamics ė = −Y M⁻¹ e give
V̇ = −zᵀ (Y + Yᵀ − Ṁ(q, q̇)) z (``docs/math.md``, section 4; Ṁ = C + Cᵀ). For a gain shape
Y₀ scaled by s, stability over an operating set holds when s > s* = sup λ_max(B⁻¹ Ṁ(q, q̇)),
B = Y₀ + Y₀ᵀ, a generalized eigenvalue. For the paper's shape Y₀ = X, B = I + 𝟙𝟙ᵀ ≻ 0 for every nv.

The decay rate is tight in the same sense: Y + Yᵀ − Ṁ ⪰ 2β M(q) gives V̇ ≤ −2βV, so
‖z‖_M = √(zᵀ M z) decays at least as e^(−βt), with
β = ½ inf λ_min(Y + Yᵀ − Ṁ(q, q̇), M(q)), a second generalized eigenvalue searched the same way.

How the suprema are bounded (``ndo_pin.certificate``):

* q̇: Ṁ is linear in q̇ and λ_max of the pencil is convex in it, so over the box
  |q̇ᵢ| ≤ dq_maxᵢ the maximum is at a vertex. Up to ``max_vertex_dof`` velocity coordinates
  every vertex is evaluated at the points that decide the result (exact in q̇); beyond, the
  triangle inequality λ_max(Σ q̇ᵢ Tᵢ) ≤ Σ dq_maxᵢ ‖Tᵢ‖₂ bounds it (sound, more conservative).
* q: a scrambled Sobol sample inside the joint limits, then local refinement (projected
  gradient ascent in the tangent space, with the eigenvalue's gradient) from the worst
  points, then a relative ``margin`` for what the search can miss. The tests check on
  independent dense samples that nothing exceeds ``c_min`` and that no point decays slower
  than ``decay_rate``.

The paper's own bound (22) rests on strict diagonal dominance of the matrix in (21), whose
middle row has |−c| + |−c| = 2c, equal to its diagonal, so the argument fails even at
q̇ = 0 (``docs/math.md``, section 5); ``ndo_pin.models.arm3r.eq22_bound`` evaluates (22)
for comparison only.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from ndo_pin.certificate import VelocityBox, maximize, norm_bound
from ndo_pin.certificate.sampling import joint_bounds, sobol_configurations
from ndo_pin.checks import finite_number, integer, positive_vector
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
        decay_rate: guaranteed exponential decay rate β of the error in the norm
            ‖z‖_M = √(zᵀ M(q) z), z = Y⁻¹ e, at the given gain, margin included [1/s]:
            ‖z(t)‖_M(q(t)) ≤ e^(−β t) ‖z(0)‖_M(q(0)), hence ‖e(t)‖ ≤ κ e^(−β t) ‖e(0)‖ with
            κ = cond(Y)·sqrt(m_max/m_min). β = ½ inf λ_min(Y + Yᵀ − Ṁ, M) over the search
            with Ṁ and M inflated by the margin; 0.0 when not stable.
        c_found: largest value of λ_max(B⁻¹ Ṁ) actually attained at a searched point, a lower
            bound of the true threshold (the gap to ``c_min`` is the conservatism).
        worst_q: configuration of ``c_found`` [rad], (nq,).
        worst_dq: velocity (a box vertex) of ``c_found`` [rad/s], (nv,); NaN on the
            norm-bound path.
        margin: relative margin added to the search's supremum.
        exact_in_velocity: True when every box vertex was evaluated at the refined points
            and the reported extremes (the sample itself is screened exhaustively while
            samples × 2^nv stays small, else by vertex ascent); False: the norm bound.
        mass_eigenvalue_bounds: (min, max) eigenvalue of M(q) over the sample [kg·m²], with
            the margin applied (for κ above).
        n_configurations: number of configurations evaluated over the box.
        rate_q: configuration of the slowest decay found [rad], (nq,); NaN when not stable.
        rate_dq: its velocity (a box vertex) [rad/s], (nv,); NaN when not stable or on the
            norm-bound path.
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
    rate_q: np.ndarray
    rate_dq: np.ndarray


def _shape_and_scale(nv: int, gain: float | ArrayLike) -> tuple[np.ndarray, float]:
    if np.ndim(gain) == 0:
        gain_matrix(nv, gain)  # validates
        return lower_triangular_ones(nv), float(gain)
    return gain_matrix(nv, gain), 1.0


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
        max_vertex_dof: evaluate every velocity-box vertex up to this nv (at the refined
            points); above, a norm bound.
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
    dq_max = positive_vector("dq_max", dq_max, nv)
    margin = finite_number("margin", margin)
    if not 0.0 <= margin <= 10.0:  # 1000 %: beyond, the certificate is meaningless
        raise InvalidInputError(f"expected a margin >= 0 (at most 10), got {margin!r}")
    for name, value, low in (
        ("n_samples", n_samples, 1),
        ("n_refine", n_refine, 0),
        ("max_vertex_dof", max_vertex_dof, 1),
        ("seed", seed, 0),
    ):
        integer(name, value, low)
    shape, scale = _shape_and_scale(nv, gain)
    box = VelocityBox(model, dq_max, seed=seed)
    lower, upper = joint_bounds(model)
    configurations = sobol_configurations(model, n_samples, seed)
    masses = np.array([pin.crba(model, box.data, q) for q in configurations])
    terms = np.array([box.terms(q) for q in configurations])
    exact = nv <= max_vertex_dof
    b_matrix = shape + shape.T

    def search(offset, metric, hint=None):
        if not exact:
            return norm_bound(box, configurations, masses, terms, offset, metric)
        return maximize(
            box,
            configurations,
            masses,
            terms,
            offset,
            metric,
            bounds=(lower, upper),
            n_refine=n_refine,
            hint=hint,
        )

    threshold = search(None, b_matrix)
    c_min = max(threshold.value, 0.0) * (1.0 + margin)
    stable = scale > c_min
    nan_q, nan_v = np.full(model.nq, np.nan), np.full(nv, np.nan)
    rate, rate_q, rate_dq, evaluated = 0.0, nan_q, nan_v, threshold.n_evaluated
    if stable:
        # λ_min(sB − (1+m)Ṁ, (1+m)M) = λ_min(sB/(1+m) − Ṁ, M): the margin covers both.
        slowest = search(scale / (1.0 + margin) * b_matrix, None, threshold.sample_vertices)
        rate, rate_q, rate_dq = max(-0.5 * slowest.value, 0.0), slowest.q, slowest.dq
        evaluated += slowest.n_evaluated
    mass_eigs = np.linalg.eigvalsh(masses)
    m_low = float(mass_eigs[:, 0].min()) / (1.0 + margin)
    m_high = float(mass_eigs[:, -1].max()) * (1.0 + margin)
    return Certificate(
        c_min=float(c_min),
        stable=bool(stable),
        scale=scale,
        decay_rate=float(rate),
        c_found=threshold.value,
        worst_q=np.asarray(threshold.q, dtype=float),
        worst_dq=np.asarray(threshold.dq, dtype=float),
        margin=float(margin),
        exact_in_velocity=exact,
        mass_eigenvalue_bounds=(m_low, m_high),
        n_configurations=evaluated,
        rate_q=np.asarray(rate_q, dtype=float),
        rate_dq=np.asarray(rate_dq, dtype=float),
    )
