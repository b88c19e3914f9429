"""``localize``: the push on the arm's surface that best explains one residual sample.

Every candidate point p of the surfaces is fitted exactly (``ndo_pin.contact.kernel``): the
force F inside the friction cone about its inward normal minimising χ² = ‖(J_p(q)ᵀF − r)/σ‖²,
scored χ² plus a penalty per joint moving its link (``ndo_pin.contact.fit``). The best
candidate gives link, point and force; every candidate within ``CONSISTENT`` of the best
score is consistent with the noise (the set shows the ambiguity: points along a force's line
of action, or on two links). A link that the joints above it see in fewer than ``MIN_RANK``
directions (links 1–2 of a 7-joint arm) has no point: it is reported unobservable.
"""

from __future__ import annotations

import math
import os

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from ndo_pin.contact.fit import Prepared, check_sigma, prepared
from ndo_pin.contact.results import CONSISTENT, MIN_RANK, Localization
from ndo_pin.contact.search import Found, search, unoccluded
from ndo_pin.contact.surfaces import ContactSurfaces, contact_surfaces
from ndo_pin.errors import InvalidInputError
from ndo_pin.models.source import as_model

__all__ = ["check_samples", "localize", "report", "setup"]

_NAN3 = (math.nan,) * 3


def setup(model, surfaces, sigma, mu) -> tuple[pin.Model, Prepared, np.ndarray]:
    """(model, Prepared, w = 1/σ) from the public arguments, checked."""
    model = as_model(model)
    if surfaces is None:
        surfaces = contact_surfaces(model)
    if not isinstance(surfaces, ContactSurfaces):
        raise InvalidInputError(
            f"expected surfaces from contact_surfaces, got {type(surfaces).__name__}"
        )
    if not (isinstance(mu, int | float) and 0.0 < mu <= 2.0):
        raise InvalidInputError(f"expected mu in (0, 2], got {mu!r}")
    return model, prepared(model, surfaces, mu), check_sigma(sigma, model.nv)


def check_samples(model: pin.Model, q: ArrayLike, residual: ArrayLike, one: bool):
    """q (N, nq) and residual (N, nv) as float arrays ((1, ·) when ``one``), checked."""
    try:
        q, r = np.asarray(q, dtype=float), np.asarray(residual, dtype=float)
    except (TypeError, ValueError):
        raise InvalidInputError("expected q and residual as arrays of real numbers") from None
    if one:
        if q.shape != (model.nq,) or r.shape != (model.nv,):
            raise InvalidInputError(
                f"expected q ({model.nq},) and residual ({model.nv},), got {q.shape} and {r.shape}"
            )
        q, r = q[None], r[None]
    elif q.ndim != 2 or r.ndim != 2 or q.shape[1] != model.nq or r.shape[1] != model.nv:
        raise InvalidInputError(
            f"expected q (N, {model.nq}) and residual (N, {model.nv}), got {q.shape} and {r.shape}"
        )
    elif len(q) != len(r) or len(q) == 0:
        raise InvalidInputError(
            f"expected as many rows (>= 1) in q as in residual, got {len(q)} and {len(r)}"
        )
    if np.isfinite(q).all() and np.isfinite(r).all():  # the common case, checked once
        return np.ascontiguousarray(q), np.ascontiguousarray(r)
    for name, x in (("q", q), ("residual", r)):
        bad = ~np.isfinite(x)
        if bad.any():
            i, j = (int(v[0]) for v in np.nonzero(bad))
            raise InvalidInputError(
                f"expected finite {name}, got {float(x[i, j])!r} at sample {i}, element {j}"
            )
    return np.ascontiguousarray(q), np.ascontiguousarray(r)


def world_points(prep: Prepared, q: np.ndarray, index: np.ndarray) -> np.ndarray:
    """(n, 3) [m] world points of the candidates ``index`` at q."""
    return prep.world_points(q, index)


def _distinct(index: np.ndarray) -> np.ndarray:
    """The entries of ``index`` at their first occurrence, in its order (a tracker's
    particles repeat candidates: each point once; cheaper than ``np.unique`` on a few
    hundred)."""
    if len(index) < 2:
        return index
    order = np.argsort(index, kind="stable")
    ranked = index[order]
    first = np.empty(len(index), dtype=bool)
    first[0] = True
    np.not_equal(ranked[1:], ranked[:-1], out=first[1:])
    return index[np.sort(order[first])]


def report(
    levels: list[Found],
    q: np.ndarray,
    w: np.ndarray,
    force_local: np.ndarray,
    misfit: float,
    delta: float = CONSISTENT,
    rank: dict[int, int] | None = None,
) -> Localization:
    """The ``Localization`` at q of the searched ``levels``: the best of the last level (with
    ``force_local`` (3,) and χ ``misfit``); consistent, every level's candidates within
    ``delta`` (times the level's best mean χ² per joint, if above 1) of its best score.
    ``rank``: {joint: rank} kept between calls (q changes little over an event), else each
    joint's rank is computed at q."""
    last = levels[-1]
    prep, best = last.prep, int(np.argmin(last.score))
    candidate = int(last.index[best])
    points, links = [], []
    for level in levels[::-1]:  # the last level's links first: its scores rank them
        # a misfit above the noise (a model error, a touch that is no point force) widens
        # the set as a reduced χ² widens a least-squares interval
        score = level.score
        at = best if level is last else int(np.argmin(score))
        chi2 = level.chi2[0, at] if len(level.chi2) == 1 else level.chi2[:, at].mean()
        bar = score[at] + delta * max(1.0, float(chi2) / len(w))
        keep = np.flatnonzero(score <= bar)
        members = _distinct(level.index[keep[np.argsort(score[keep], kind="stable")]])
        points.append(world_points(level.prep, q, members))
        names = level.prep.surfaces.links
        links += [names[i] for i in dict.fromkeys(level.prep.surfaces.link[members].tolist())]
    consistent = points[0] if len(points) == 1 else np.concatenate(points)
    links = tuple(dict.fromkeys(links))
    link = prep.surfaces.links[int(prep.surfaces.link[candidate])]
    joint = int(prep.joint[candidate])
    if rank is None or joint not in rank:
        seen = prep.rank(q, joint, w)
        if rank is not None:
            rank[joint] = seen
    else:
        seen = rank[joint]
    observable = seen >= MIN_RANK
    if not observable:
        nan = np.array(_NAN3)
        return Localization(None, nan, nan.copy(), nan.copy(), misfit, math.nan, consistent,
                            links, False)  # fmt: skip
    point, local, force = prep.world(q, candidate, force_local)
    apart = consistent - point
    spread = math.sqrt(float(np.einsum("ij,ij->i", apart, apart).max()))
    return Localization(link, point, local, force, misfit, spread, consistent, links, True)


def localize(
    model: pin.Model | str | os.PathLike,
    q: ArrayLike,
    residual: ArrayLike,
    *,
    sigma: float | ArrayLike | None = None,
    surfaces: ContactSurfaces | None = None,
    mu: float = 0.5,
) -> Localization:
    """The single push that best explains one residual sample, over every candidate.

    Args:
        model: a ``pinocchio.Model``, a robot name or a URDF path.
        q: (nq,) [rad] the configuration.
        residual: (nv,) [N·m] the external joint torque (tared: minus its contact-free
            level), r ≈ J_c(q)ᵀ F.
        sigma: the residual's noise per joint [N·m], a number or (nv,) (the detector's quiet
            window gives it); ``DEFAULT_SIGMA`` if None.
        surfaces: the candidates (``contact_surfaces(model)`` if None).
        mu: friction coefficient of the cone (its half-angle is atan μ).

    Returns:
        The ``Localization``.

    Raises:
        InvalidInputError: wrong shapes, non-finite values, σ <= 0, surfaces of another
            model (the message names the argument and the element).

    Calls with the same model and surfaces share one Pinocchio ``Data``: run them from one
    thread (a ``ContactTracker`` has its own).
    """
    model, prep, w = setup(model, surfaces, sigma, mu)
    q, r = check_samples(model, q, residual, one=True)
    levels = unoccluded(search(prep, prep.blocks(q, r, w)), q[0], 0)
    last = levels[-1]
    best = int(np.argmin(last.score))
    return report(levels, q[0], w, last.force[0, best], math.sqrt(last.chi2[0, best]))
