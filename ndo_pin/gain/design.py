"""``design_gain``: the fastest certified NDO gain Y for a noise budget, or the quietest for a rate.

The rate of :func:`ndo_pin.certify` is β = ½ inf λ_min(Y + Yᵀ − Ṁ(q, q̇), M(q)), and
Y + Yᵀ − Ṁ ⪰ 2β M is linear in (Y, β): over sampled configurations and velocity-box vertices
the best gain is a semidefinite program. The noise figure is ‖Y Σ‖_F with Σ = diag(σ): the
RMS of what white velocity noise of σⱼ per joint adds to f̂ through p = Y q̇ (the observer's
low-pass part adds little on top at a 1 kHz sample rate; a test measures it).

1. Cutting planes in q̇: each sampled q starts with its worst vertex for λ_max(Ṁ, M) and its
   negative; after every solve the vertex where the new Y decays slowest is added, until no
   vertex at any sample is slower than the SDP's β.
2. Sampled constraints are no proof: ``certify`` checks Y with its own search and margin. If
   it finds a slower point, that configuration joins the samples and the SDP is solved again
   (the design backs off); for a required rate the target is raised by the shortfall.

Why symmetric by default: only Y + Yᵀ enters the constraints, and with equal σ per joint a
skew part K only adds noise (‖S + K‖_F² = ‖S‖_F² + ‖K‖_F²; docs/gain.md).
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass
from functools import partial

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from ndo_pin import timing
from ndo_pin.certificate import VelocityBox, whitened
from ndo_pin.certificate.sampling import sobol_configurations
from ndo_pin.certify import Certificate, certify
from ndo_pin.checks import finite_number, integer
from ndo_pin.errors import InvalidInputError
from ndo_pin.gain.sdp import solve_gain_sdp
from ndo_pin.gain.units import per_joint, velocity_box
from ndo_pin.models.source import as_model

__all__ = ["SHAPES", "GainDesign", "design_gain"]

SHAPES = ("symmetric", "diagonal", "paper")
MAX_SAMPLES = 1 << 12
"""Configurations in the SDP at most: two LMIs each to start, more as cutting planes."""
MAX_CERTIFY = 1 << 20
"""Configurations ``certify`` searches at most (its memory is O(n_certify·nv²))."""


@dataclass(frozen=True)
class GainDesign:
    """Result of :func:`design_gain`.

    Attributes:
        gain: Y, (nv, nv); entry (i, j) in [effort of joint i]·s/[unit of joint j]
            (N·m·s/rad between revolute joints, N·s/m between prismatic ones).
        decay_rate: the rate ``certify`` guarantees for Y (margin included) [1/s].
        sampled_rate: the SDP's β over its samples [1/s] (≥ ``decay_rate`` up to the margin).
        noise: ‖Y Σ‖_F, the RMS feedthrough of the velocity noise into f̂ [effort units; N·m
            on a revolute arm with σ in rad/s; ‖Y‖_F when σ = 1].
        velocity_noise: σ per joint [rad/s or m/s], (nv,).
        shape: "symmetric", "diagonal" or "paper" (Y = c·X).
        certificate: ``certify``'s result for Y.
        status: the solver's status of the last solve, and whether certify agreed.
        solve_time: wall time of the SDP solves [s] (certification not included).
        n_constraints: linear matrix inequalities in the last solve.
        rounds: SDP solves.
    """

    gain: np.ndarray
    decay_rate: float
    sampled_rate: float
    noise: float
    velocity_noise: np.ndarray
    shape: str
    certificate: Certificate
    status: str
    solve_time: float
    n_constraints: int
    rounds: int


def _screen(box, terms, masses, offset, exact):
    """Per sample: max over the box of λ_max(Ṁ − A, M) (every vertex, or by ascent), its vertex."""
    white, off = whitened(terms, masses, offset, None)
    if exact:
        return box.exact(white, off)
    return box.ascent(white, off, box.random_vertices((len(terms), 8)))


def _slowest(box, terms, masses, gain, exact):
    """Per sample: the slowest rate ½ λ_min(Y + Yᵀ − Ṁ, M) over the box and its vertex."""
    values, vertices = _screen(box, terms, masses, gain + gain.T, exact)
    return -0.5 * values, vertices


def design_gain(
    model: pin.Model | str,
    dq_max: float | ArrayLike = 1.0,
    *,
    noise: float | None = None,
    rate: float | None = None,
    shape: str = "symmetric",
    velocity_noise: float | ArrayLike = 1.0,
    n_samples: int = 64,
    n_certify: int = 512,
    margin: float = 0.02,
    agreement: float = 0.05,
    seed: int = 0,
) -> GainDesign:
    """Design the NDO gain Y: the fastest certified rate for a noise budget, or vice versa.

    Args:
        model: nominal Pinocchio model, or anything ``load_model`` takes.
        dq_max: velocity box per joint [rad/s or m/s], scalar or (nv,), > 0.
        noise: budget of ‖Y Σ‖_F (see :class:`GainDesign`); give this or ``rate``.
        rate: the decay rate to certify [1/s]; the design then has the least noise.
        shape: "symmetric" (default), "diagonal", or "paper" (the best c for c·X).
        velocity_noise: σ per joint [rad/s or m/s], scalar or (nv,), > 0; weights the noise
            figure, so mixed revolute/prismatic models compare like with like.
        n_samples: configurations in the SDP (Sobol, rounded up to a power of two).
        n_certify: configurations ``certify`` searches (a different Sobol stream).
        margin: ``certify``'s margin.
        agreement: relative gap accepted, for a noise budget, between certify's rate and the
            SDP's samples evaluated under the same margin (for a required rate, certify must
            reach the rate itself).
        seed: seed of both samples.

    Returns:
        A :class:`GainDesign`.

    Raises:
        InvalidInputError: not exactly one of ``noise`` and ``rate``, a budget that is not a
            positive finite number, an unknown shape, bad ``dq_max`` / ``velocity_noise``,
            ``agreement`` outside [0, 1), or ``n_samples`` (≤ ``MAX_SAMPLES``),
            ``n_certify`` (≤ ``MAX_CERTIFY``), ``seed`` not integers in range; an SDP that
            is infeasible or unbounded for these numbers.
        GainError: Clarabel failed on the SDP (numbers it cannot scale, e.g. dq_max or
            velocity_noise of 1e300) or panicked.
    """
    model = as_model(model)
    if (noise is None) == (rate is None):
        raise InvalidInputError(
            f"expected exactly one of noise= and rate=, got noise={noise!r}, rate={rate!r}"
        )
    target = noise if rate is None else rate
    value = target[()] if isinstance(target, np.ndarray) and target.ndim == 0 else target
    # a bool, a string or an array is no budget (float("1") would pass a bare float() check)
    if (
        isinstance(value, bool | np.bool_)
        or not isinstance(value, numbers.Real)
        or not (np.isfinite(value) and value > 0)
    ):
        raise InvalidInputError(f"expected a positive finite noise or rate, got {target!r:.80}")
    noise = None if noise is None else float(value)
    agreement = finite_number("agreement", agreement)
    if not 0.0 <= agreement < 1.0:
        raise InvalidInputError(f"expected agreement in [0, 1), got {agreement!r}")
    for name, count, low, high in (
        ("n_samples", n_samples, 1, MAX_SAMPLES),
        ("n_certify", n_certify, 1, MAX_CERTIFY),
        ("seed", seed, 0, None),
    ):
        integer(name, count, low, high)
    if shape not in SHAPES:
        raise InvalidInputError(f"expected a shape in {SHAPES}, got {shape!r}")
    dq_max = velocity_box(model, dq_max)
    sigma = per_joint(model, "velocity_noise", velocity_noise)
    box = VelocityBox(model, dq_max, seed=seed)
    configurations = sobol_configurations(model, n_samples, seed + 1)
    exact = len(configurations) * box.n_vertices <= 1 << 16
    data = model.createData()
    masses = [pin.crba(model, data, q) for q in configurations]
    terms = [box.terms(q) for q in configurations]
    # Start: at each sample, the vertex of largest λ_max(Ṁ, M) and its negative.
    first = _screen(box, np.array(terms), np.array(masses), None, exact)[1]
    active = [(k, v) for k in range(len(terms)) for v in (first[k], -first[k])]
    goal = None if rate is None else float(rate)
    # Configurations certify's search would start from: where to look for what the SDP missed.
    pool = sobol_configurations(model, n_certify // 4, seed + 3)
    pool_masses = np.array([pin.crba(model, data, q) for q in pool])
    pool_terms = np.array([box.terms(q) for q in pool])
    pool_exact = len(pool) * box.n_vertices <= 1 << 16
    solve_time, rounds, agreed = 0.0, 0, False
    gain, beta, status, cert = None, np.nan, "not solved", None
    for _ in range(4):  # certify rounds
        stacked_terms, stacked_masses = np.array(terms), np.array(masses)  # samples grow below
        for _ in range(12):  # cutting-plane rounds in velocity
            mdots = [np.einsum("v,vij->ij", v, terms[k]) for k, v in active]
            mass_of = [masses[k] for k, _ in active]
            seconds, (gain, beta, status) = timing.wall(
                partial(solve_gain_sdp, mdots, mass_of, sigma, shape, noise, goal)
            )
            solve_time, rounds = solve_time + seconds, rounds + 1
            if gain is None:
                wanted = f"rate {goal!r} 1/s" if noise is None else f"noise budget {noise!r}"
                raise InvalidInputError(
                    f"the gain SDP is {status}: no {shape} gain for {wanted} at dq_max"
                    f" {dq_max.tolist()}, velocity_noise {sigma.tolist()}"
                )
            slow, vertices = _slowest(box, stacked_terms, stacked_masses, gain, exact)
            behind = np.flatnonzero(slow < beta - 1e-4 * abs(beta) - 1e-6)
            if behind.size == 0:
                break
            active += [(int(k), vertices[k]) for k in behind]
        cert = certify(model, gain, dq_max, n_samples=n_certify, margin=margin, seed=seed + 2)
        # Compare like with like: the SDP's own samples under certify's margin (Y/(1 + m)).
        shrunk = _slowest(box, stacked_terms, stacked_masses, gain / (1 + margin), exact)[0]
        wanted = (1.0 - agreement) * shrunk.min() if rate is None else float(rate)
        if cert.decay_rate >= wanted:
            agreed = True
            break
        # certify found slower configurations: sample them, and the pool's slow ones, again.
        extra = [cert.rate_q if cert.stable else cert.worst_q]
        pool_slow, _ = _slowest(box, pool_terms, pool_masses, gain, pool_exact)
        extra += [pool[k] for k in np.argsort(pool_slow)[:16] if pool_slow[k] < beta]
        for q in extra:
            configurations.append(q)
            masses.append(pin.crba(model, data, q))
            terms.append(box.terms(q))
            k = len(terms) - 1
            vertex = (
                _slowest(box, terms[k][None], masses[k][None], gain, True)[1][0]
                if exact
                else cert.rate_dq
            )
            active += [(k, vertex), (k, -vertex)]
        if rate is not None and cert.decay_rate > 0:
            goal = goal * float(rate) / cert.decay_rate
    gain.setflags(write=False)
    return GainDesign(
        gain=gain,
        decay_rate=cert.decay_rate,
        sampled_rate=beta,
        noise=float(np.linalg.norm(gain * sigma)),
        velocity_noise=sigma,
        shape=shape,
        certificate=cert,
        status=f"{status}; certify {'agrees' if agreed else 'does not agree'}",
        solve_time=solve_time,
        n_constraints=len(active),
        rounds=rounds,
    )
