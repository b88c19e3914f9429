"""Coarse to fine: the search over the candidates that ``localize`` and ``localize_event`` share.

Level after level the best candidates of one level pick the next level's candidates: those
within ``REFINE_RADIUS`` spacings of them on the same link. The levels are the surfaces'
coarse subset (``fit.COARSE`` apart, when asked), the surfaces themselves, and the surfaces
sampled ``fit.FINE`` times closer (``Prepared.fine``), so the reported point and consistent
set are at a few millimetres whatever spacing the surfaces have. A level's score is the mean
χ² over the samples given plus the depth penalty.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ndo_pin.contact.fit import COARSE, Prepared
from ndo_pin.contact.results import CONSISTENT

__all__ = ["Found", "search"]

KEEP = 48  # candidates of a level that seed the next
REFINE_RADIUS = 1.6  # [spacings of the level left] the neighbourhood searched next


class Found(NamedTuple):
    """One level's candidates: prep (their ``Prepared``), index (n,), chi2 (S, n),
    force (S, n, 3) in the joints' frames [N], score (n,)."""

    prep: Prepared
    index: np.ndarray
    chi2: np.ndarray
    force: np.ndarray
    score: np.ndarray


def _scored(prep: Prepared, blocks: tuple, index: np.ndarray) -> Found:
    chi2, force = prep.fit(blocks, index)
    return Found(prep, index, chi2, force, chi2.mean(axis=0) + prep.penalty[index])


def _seeds(found: Found) -> np.ndarray:
    """The level's best: up to KEEP within CONSISTENT of the best, and always the best few."""
    order = np.argsort(found.score)[:KEEP]
    near = found.score[order] <= found.score[order[0]] + 4.0 * CONSISTENT
    near[: min(8, len(order))] = True
    return found.index[order[near]]


def _next(found: Found, target: Prepared, spacing: float) -> np.ndarray:
    seeds = _seeds(found)
    surfaces = found.prep.surfaces
    names = [surfaces.links[int(i)] for i in surfaces.link[seeds]]
    links = np.array([target.surfaces.links.index(n) for n in names])
    index = target.near(found.prep.point[seeds], links, REFINE_RADIUS * spacing)
    return index


def search(prep: Prepared, blocks: tuple, coarse: bool) -> list[Found]:
    """The levels searched, the last one the fine candidates around the best of all (or,
    with ``coarse``, of the coarse subset first), scored on the samples of ``blocks``."""
    if coarse and len(prep.coarse) < len(prep.surfaces):
        levels = [_scored(prep, blocks, prep.coarse)]
        levels.append(_scored(prep, blocks, _next(levels[-1], prep, COARSE)))
    else:
        levels = [_scored(prep, blocks, np.arange(len(prep.surfaces), dtype=np.int64))]
    fine = prep.fine
    if fine is not prep:
        levels.append(_scored(fine, blocks, _next(levels[-1], fine, prep.surfaces.spacing)))
    return levels
