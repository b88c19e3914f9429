"""Localized contacts on a page: the force at the estimated point, the candidates around it.

For each localized ``Contact`` (``detect_contacts(..., localize=True)`` or ``live
--localize``), :func:`contact_arrows` gives the force as an arrow at the contact point while
the event lasts (per sample, from its ``EventLocalization.samples`` when it has them, else
the event's point and force at the residual's peak; a zero arrow between events), and
:func:`draw_contacts` adds the candidates consistent with the noise (``consistent``, world
points at the event's pose) as dots: how far along the link the estimate could be.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

__all__ = [
    "CONSISTENT",
    "CONTACT_FORCE",
    "POINTS_COLOR",
    "contact_arrows",
    "draw_contacts",
    "localized_only",
]

CONTACT_FORCE = "contact force (localized)"
"""The arrow series' legend label."""
CONSISTENT = "consistent contact points"
"""The dots' legend label."""
POINTS_COLOR = "#ffbf00"  # amber: apart from the arm's blue and grey and the arrows' colours
_MAX_DOTS = 400  # per event: enough to show the spread, small in the page


def localized_only(contacts: Sequence[Any]) -> list[Any]:
    """The contacts with a point (localized on a link)."""
    return [c for c in contacts if getattr(c, "link", None) is not None
            and np.all(np.isfinite(np.asarray(c.point, dtype=float)))]  # fmt: skip


def contact_arrows(t: np.ndarray, contacts: Sequence[Any]) -> tuple[np.ndarray, np.ndarray] | None:
    """(origins (N, 3) [m], forces (N, 3) [N]) at the times ``t`` (N,) [s], or None when no
    contact is localized."""
    found = localized_only(contacts)
    if not found:
        return None
    t = np.asarray(t, dtype=float)
    origins = np.tile(np.asarray(found[0].point, dtype=float), (len(t), 1))
    forces = np.zeros((len(t), 3))
    for c in found:
        inside = (t >= c.start) & (t <= c.end)
        origins[inside] = c.point
        forces[inside] = c.force
        track = getattr(getattr(c, "localization", None), "samples", None)
        if track is not None and len(track.t) and inside.any():
            nearest = np.clip(np.searchsorted(track.t, t[inside]), 0, len(track.t) - 1)
            points, pushes = np.asarray(track.point), np.asarray(track.force)
            good = np.all(np.isfinite(points[nearest]), axis=1) & np.all(
                np.isfinite(pushes[nearest]), axis=1
            )
            rows = np.flatnonzero(inside)[good]
            origins[rows], forces[rows] = points[nearest[good]], pushes[nearest[good]]
    return origins, forces


def draw_contacts(scene: Any, contacts: Sequence[Any]) -> int:
    """Add each localized contact's consistent candidates to ``scene`` (``Scene.add_points``)
    and a dot at its point; the number of contacts drawn."""
    found = localized_only(contacts)
    for c in found:
        consistent = getattr(getattr(c, "localization", None), "consistent", None)
        dots = np.asarray(c.point, dtype=float).reshape(1, 3)
        if consistent is not None and len(consistent):
            keep = np.linspace(0, len(consistent) - 1, min(len(consistent), _MAX_DOTS))
            dots = np.vstack([dots, np.asarray(consistent, dtype=float)[keep.astype(int)]])
        scene.add_points(CONSISTENT, dots, POINTS_COLOR, size=0.012)
    return len(found)
