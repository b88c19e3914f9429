"""Coarse to fine: the search over the candidates that ``localize`` and ``localize_event`` share.

Level 0 scores every candidate of the surfaces on one sample (for an event: the mean of its
strong samples, whose noise is the smallest); its best ``KEEP`` candidates, and the best
``PER_LINK`` of every link (so that a link whose best point fell between candidates still
gets its look), pick level 1: the candidates of the surfaces sampled ``fit.FINE`` times
closer (``Prepared.fine``) within ``REFINE_RADIUS`` spacings of them on the same link,
scored on every sample given. The reported point and consistent set are thus at a few
millimetres whatever the surfaces' spacing. A level's score is the mean χ² over its samples
plus the depth penalty.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ndo_pin.contact.fit import Prepared

__all__ = ["Found", "search", "unoccluded"]

KEEP = 32  # level 0's best that seed level 1
PER_LINK = 3  # and the best of each link
REFINE_RADIUS = 1.6  # [spacings of level 0] the neighbourhood searched at level 1


class Found(NamedTuple):
    """One level's candidates: prep (their ``Prepared``), index (n,), chi2 (S, n),
    force (S, n, 3) in the joints' frames [N], score (n,)."""

    prep: Prepared
    index: np.ndarray
    chi2: np.ndarray
    force: np.ndarray
    score: np.ndarray


def scored(prep: Prepared, blocks: tuple, index: np.ndarray) -> Found:
    """The candidates ``index`` of ``prep`` fitted on the samples of ``blocks``."""
    chi2, force = prep.fit(blocks, index)
    return Found(prep, index, chi2, force, chi2.mean(axis=0) + prep.penalty[index])


def _seeds(found: Found) -> np.ndarray:
    order = np.argsort(found.score, kind="stable")
    link = found.prep.surfaces.link[found.index[order]]
    rank_in_link = np.zeros(len(order), dtype=np.int64)
    for i in np.unique(link):
        rows = link == i
        rank_in_link[rows] = np.arange(rows.sum())
    keep = (np.arange(len(order)) < KEEP) | (rank_in_link < PER_LINK)
    return found.index[order[keep]]


def search(prep: Prepared, blocks: tuple, seed_blocks: tuple | None = None) -> list[Found]:
    """[level 0, level 1] (level 0 alone if the surfaces are already the finest).

    Args:
        prep: the surfaces' ``Prepared``.
        blocks: the samples level 1 is scored on.
        seed_blocks: the one sample level 0 is scored on (``blocks`` if None).
    """
    first = scored(prep, blocks if seed_blocks is None else seed_blocks,
                   np.arange(len(prep.surfaces), dtype=np.int64))  # fmt: skip
    fine = prep.fine
    if fine is prep:
        return [first]
    seeds = _seeds(first)
    names = prep.surfaces.links
    links = np.array([fine.surfaces.links.index(names[int(i)]) for i in prep.surfaces.link[seeds]])
    index = fine.near(prep.point[seeds], links, REFINE_RADIUS * prep.surfaces.spacing)
    return [first, scored(fine, blocks, index)]


def unoccluded(levels: list[Found], q: np.ndarray, sample: int) -> list[Found]:
    """The levels with the last one's best ``TOP`` candidates whose pusher would stand inside
    the arm (``ndo_pin.contact.occlusion``, force of sample ``sample``, arm at q) scored
    out (infinite), unless all of them are."""
    from ndo_pin.contact.occlusion import TOP, occluded

    last, first = levels[-1], levels[0]
    order = np.argsort(last.score)[:TOP]
    point, force = last.prep.world_points(q, last.index[order], last.force[sample, order])
    size = np.linalg.norm(force, axis=1, keepdims=True)
    direction = force / np.where(size > 0, size, 1.0)
    every = np.arange(len(first.prep.surfaces))
    surface, normal = first.prep.world_points(q, every, first.prep.surfaces.normal)
    spacing = first.prep.surfaces.spacing
    hidden = occluded(point, direction, surface, spacing, normal) & (size[:, 0] > 0)
    if hidden.all() or not hidden.any():
        return levels
    score = last.score.copy()
    score[order[hidden]] = np.inf
    return [*levels[:-1], last._replace(score=score)]
