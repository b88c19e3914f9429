"""A push comes from outside: the pusher stands on the ray from the point against the force.

Points of one rigid body along a force's line of action give the joints the same torques, so
a push on link 7 whose line goes on through a finger fits a point on the finger as well
(tests/test_contact_truth.py saw link 7 and the hand blamed on the fingers). Only one of
them can be touched: the ray p − s·F/‖F‖ (s in (0, ``REACH``]) from the other runs through
the arm. The test uses the candidates, with their outward normals, as the arm's surface: a
point of the ray is inside the arm when it lies behind its nearest candidate (below the
tangent plane there) by more than ``BEHIND`` spacings. A ray that enters a link spends
centimetres inside it, so the test does not depend on passing near a candidate; one that
grazes a surface stays in front of it. It looks from ``NEAR`` on: at a joint the
neighbouring link's shell can be a few millimetres across the ray (an earlier test, "within
0.4 spacings of a candidate from 3 cm on", let a push on link 7 be named on the hand whose
ray crossed link 7 3 cm away; tests/test_contact_truth.py).
"""

from __future__ import annotations

import numpy as np

__all__ = ["BEHIND", "DEEP", "NEAR", "REACH", "TOP", "occluded"]

REACH = 0.3  # [m] how far from the point the pusher must find free space
NEAR = 0.006  # [m] with normals: the ray is looked at from here on
BEHIND = 0.3  # spacings behind the nearest candidate's tangent plane that count as inside
DEEP = 0.1  # [m] farther than this from every candidate is outside the arm
TOP = 32  # the best candidates checked


def occluded(
    point: np.ndarray,
    direction: np.ndarray,
    surface: np.ndarray,
    spacing: float,
    normal: np.ndarray,
) -> np.ndarray:
    """(n,) bool: whether the ray from each point (n, 3) [m] against its force's direction
    (n, 3) (unit), from ``NEAR`` to ``REACH`` [m], runs through the arm: a sample of it
    (every 0.25 spacing) behind its nearest surface point (k, 3) [m] by more than ``BEHIND``
    spacings, along that point's outward unit normal (k, 3)."""
    from scipy.spatial import cKDTree

    s = np.arange(NEAR, REACH, 0.25 * spacing)
    samples = (point[:, None, :] - s[None, :, None] * direction[:, None, :]).reshape(-1, 3)
    distance, index = cKDTree(surface).query(samples, distance_upper_bound=DEEP)
    index = np.minimum(index, len(surface) - 1)
    depth = np.einsum("ij,ij->i", samples - surface[index], normal[index])
    inside = np.isfinite(distance) & (depth < -BEHIND * spacing)
    return inside.reshape(len(point), len(s)).any(axis=1)
