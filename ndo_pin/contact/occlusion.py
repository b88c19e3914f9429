"""A push comes from outside: the pusher stands on the ray from the point against the force.

Points of one rigid body along a force's line of action give the joints the same torques, so
a push on link 7 whose line goes on through a finger fits a point on the finger as well
(tests/test_contact_truth.py saw link 7 and the hand blamed on the fingers). Only one of
them can be touched: the ray p − s·F/‖F‖ (s in (0, ``REACH``]) from the other runs through
the arm. The test uses the candidates as the arm's surface: a ray through the arm crosses its
surface, and so passes within about half a spacing of a candidate; the ray's first ``CLEAR``
is not looked at (p's own surface about it, which the ray leaves at ≥ 63° for μ = 0.5).
"""

from __future__ import annotations

import numpy as np

__all__ = ["CLEAR", "REACH", "TOP", "occluded"]

REACH = 0.3  # [m] how far from the point the pusher must find free space
CLEAR = 0.03  # [m] candidates this close to the point are its own surface
TOP = 32  # the best candidates checked


def occluded(
    point: np.ndarray, direction: np.ndarray, surface: np.ndarray, spacing: float
) -> np.ndarray:
    """(n,) bool: whether the ray from each point (n, 3) [m] against its force's direction
    (n, 3) (unit), from ``CLEAR`` to ``REACH`` [m], passes within 0.4 ``spacing`` [m] of
    a surface point (k, 3) [m] (the ray sampled every 0.25 spacing, a k-d tree of the
    surface)."""
    from scipy.spatial import cKDTree

    step = 0.25 * spacing
    s = np.arange(CLEAR, REACH, step)
    samples = point[:, None, :] - s[None, :, None] * direction[:, None, :]
    distance, _ = cKDTree(surface).query(samples.reshape(-1, 3), distance_upper_bound=0.4 * spacing)
    return np.isfinite(distance).reshape(len(point), len(s)).any(axis=1)
