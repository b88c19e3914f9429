"""``localize_event``: one contact over a whole event, and the force it carried sample by sample.

Over an event the contact point stays on the link while the force changes, so every sample
of the event scores the same candidate: its score is the mean over samples of the per-sample
χ² (each with its own best force in the cone). The samples scored are up to ``SAMPLES`` of
those where ‖r/σ‖ is at least half its peak (evenly spread, the peak among them): the strong
part of the event, where noise matters least; the search goes coarse to fine
(``ndo_pin.contact.search``), its first level on the mean of those samples. Then the best
point's force is fitted at every sample of the event (``SampleTrack``).
"""

from __future__ import annotations

import math
import os

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from ndo_pin.contact import kernel
from ndo_pin.contact.fit import RIDGE, Prepared
from ndo_pin.contact.localize import check_samples, report, setup
from ndo_pin.contact.results import EventLocalization, SampleTrack
from ndo_pin.contact.search import search, unoccluded
from ndo_pin.contact.surfaces import ContactSurfaces
from ndo_pin.errors import InvalidInputError

__all__ = ["SAMPLES", "localize_event", "strong_samples", "track_point"]

SAMPLES = 16  # samples of an event scored together
STRONG = 0.5  # a sample is strong when ‖r/σ‖ is at least this fraction of its peak


def strong_samples(norm: np.ndarray, count: int = SAMPLES) -> np.ndarray:
    """Up to ``count`` sample indices, evenly spread over the strong ones, the peak included."""
    peak = int(np.argmax(norm))
    strong = np.flatnonzero(norm >= STRONG * norm[peak])
    if len(strong) > count:
        strong = strong[np.unique(np.linspace(0, len(strong) - 1, count).round().astype(int))]
    return np.union1d(strong, [peak])


def track_point(
    prep: Prepared, q: np.ndarray, r: np.ndarray, w: np.ndarray, candidate: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The candidate's world point (N, 3) [m], best force (N, 3) [N] and χ (N,) per sample."""
    model, data = prep.model, prep.data
    joint = int(prep.joint[candidate])
    N = len(q)
    J = np.empty((N, 6, model.nv))
    R, o = np.empty((N, 3, 3)), np.empty((N, 3))
    for s in range(N):
        J[s] = pin.computeJointJacobian(model, data, q[s], joint)
        pin.forwardKinematics(model, data, q[s])
        R[s], o[s] = data.oMi[joint].rotation, data.oMi[joint].translation
    J *= w
    blocks = kernel.blocks(J[:, None], r * w)
    point = prep.point[candidate][None]
    chi2, F = kernel.fit(blocks, np.zeros(1), point, prep.G[candidate][None], np.zeros(1), RIDGE)
    world = np.einsum("sab,b->sa", R, point[0]) + o
    return world, np.einsum("sab,sb->sa", R, F[:, 0]), np.sqrt(chi2[:, 0])


def localize_event(
    model: pin.Model | str | os.PathLike,
    q: ArrayLike,
    residual: ArrayLike,
    *,
    sigma: float | ArrayLike | None = None,
    surfaces: ContactSurfaces | None = None,
    t: ArrayLike | None = None,
    mu: float = 0.5,
) -> EventLocalization:
    """The single fixed contact point that best explains an event's residual.

    Args:
        model: a ``pinocchio.Model``, a robot name or a URDF path.
        q: (N, nq) [rad] the configurations of the event's samples (onset to end).
        residual: (N, nv) [N·m] the external joint torque at those samples, tared (minus
            the level before the event).
        sigma: the residual's noise per joint [N·m], a number or (nv,); ``DEFAULT_SIGMA``
            if None.
        surfaces: the candidates (``contact_surfaces(model)`` if None).
        t: (N,) [s] the samples' times (for ``samples.t``; the indices if None).
        mu: friction coefficient of the cone.

    Returns:
        The ``EventLocalization``: the point, the force at the residual's peak, the
        consistent set, and the force at that point at every sample.

    Raises:
        InvalidInputError: wrong shapes or non-finite values (the message names them).
    """
    model, prep, w = setup(model, surfaces, sigma, mu)
    q, r = check_samples(model, q, residual, one=False)
    if t is None:
        times = np.arange(len(q), dtype=float)
    else:
        times = np.asarray(t, dtype=float).copy()
        if times.shape != (len(q),) or not np.all(np.isfinite(times)):
            raise InvalidInputError(f"expected t ({len(q)},) finite [s], got {times.shape}")
    norm = np.linalg.norm(r * w, axis=1)
    chosen = strong_samples(norm)
    peak = int(np.argmax(norm))
    at = int(np.searchsorted(chosen, peak))
    mean = prep.blocks(q[peak][None], r[chosen].mean(axis=0)[None], w)
    levels = unoccluded(search(prep, prep.blocks(q[chosen], r[chosen], w), mean), q[peak], at)
    last = levels[-1]
    best = int(np.argmin(last.score))
    misfit = math.sqrt(float(last.chi2[:, best].mean()))
    found = report(levels, q[peak], w, last.force[at, best], misfit)
    if found.link is None:
        nan = np.full((len(q), 3), math.nan)
        track = SampleTrack(times, nan, nan.copy(), np.full(len(q), math.nan))
    else:
        track = SampleTrack(times, *track_point(last.prep, q, r, w, int(last.index[best])))
    return EventLocalization(
        found.link, found.point, found.point_local, found.force, misfit, found.spread,
        found.consistent, found.consistent_links, found.observable,
        float(np.linalg.norm(found.force)), peak, track,
    )  # fmt: skip
