"""``ContactTracker``: a contact particle filter for one event, one sample at a time.

After Manuelli & Tedrake (IROS 2016): particles are candidate points (of the surfaces
sampled ``fit.FINE`` times closer); each carries a running mean of its per-sample χ² (over
the event's samples so far, then an exponential mean over the last ~1/``FORGET`` samples,
so that the early samples of a rising push do not dominate). At every sample all particles
are fitted (``ndo_pin.contact.kernel``); the worst ``REPLACE`` of them are replaced: most
by a jitter of the best ones (the nearest candidate of the same link to a point moved by a
normal draw of ``JITTER`` [m]), which inherit their parent's mean; a few by a rotating slice
of the coarse candidates over the whole arm, so that a contact first blamed on the wrong
link is found. The estimate of a sample is the best particle (score = mean χ² + the depth
penalty) with the force fitted at that sample.
"""

from __future__ import annotations

import math
import os

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from ndo_pin.contact.event import track_point
from ndo_pin.contact.localize import check_samples, report, setup
from ndo_pin.contact.results import EventLocalization, Localization, SampleTrack
from ndo_pin.contact.search import Found
from ndo_pin.contact.surfaces import ContactSurfaces
from ndo_pin.errors import InvalidInputError

__all__ = ["ContactTracker"]

FORGET = 0.02  # the running mean's least weight on a new sample
REPLACE = 0.15  # the fraction of the particles replaced per sample
GLOBAL = 0.25  # the fraction of those drawn from the coarse candidates of the whole arm
JITTER = 0.006  # [m] standard deviation of a jittered particle's move


class ContactTracker:
    """A contact particle filter, started at an event's onset and updated every sample.

    Args:
        model: a ``pinocchio.Model``, a robot name or a URDF path.
        surfaces: the candidates (``contact_surfaces(model)`` if None); particles live on
            them sampled three times closer.
        sigma: the residual's noise per joint [N·m], a number or (nv,).
        particles: the number of particles (>= 20).
        seed: the resampling's random seed.
        mu: friction coefficient of the cone.

    Raises:
        InvalidInputError: a bad argument (named in the message).
    """

    def __init__(
        self,
        model: pin.Model | str | os.PathLike,
        *,
        surfaces: ContactSurfaces | None = None,
        sigma: float | ArrayLike | None = None,
        particles: int = 300,
        seed: int = 0,
        mu: float = 0.5,
    ) -> None:
        if isinstance(particles, bool) or not isinstance(particles, int) or particles < 20:
            raise InvalidInputError(f"expected particles as an integer >= 20, got {particles!r}")
        self.model, self._prep, self._w = setup(model, surfaces, sigma, mu)
        self._fine = self._prep.fine
        self._count = particles
        self._rng = np.random.default_rng(seed)
        self._rank: dict[int, int] = {}
        self._started = False

    def _fit(self, q: np.ndarray, r: np.ndarray, index: np.ndarray):
        chi2, F = self._fine.fit(self._fine.blocks(q, r, self._w), index)
        return chi2[0], F[0]

    def start(self, q: ArrayLike, residual: ArrayLike, t: float | None = None) -> Localization:
        """Seed the particles on the first sample of an event (the detector's onset).

        Args:
            q: (nq,) [rad]. residual: (nv,) [N·m], tared. t: the sample's time [s].
        """
        q, r = check_samples(self.model, q, residual, one=True)
        prep = self._prep
        chi2, _ = prep.fit(prep.blocks(q, r, self._w), prep.coarse)
        score = chi2[0] + prep.penalty[prep.coarse]
        seeds = prep.coarse[np.argsort(score)[: max(self._count // 6, 4)]]
        self._particles = self._around(seeds, prep, self._count)
        chi2, F = self._fit(q, r, self._particles)
        self._mean, self._n = chi2.copy(), 1
        self._cursor = 0
        self._t, self._q, self._r = [], [], []
        self._started = True
        return self._record(q, r, t, chi2, F)

    def _around(self, seeds: np.ndarray, prep, count: int) -> np.ndarray:
        """``count`` fine candidates: jitters about the ``seeds`` of ``prep``, cycled."""
        fine = self._fine
        parents = np.resize(seeds, count)
        names = [prep.surfaces.links[int(i)] for i in prep.surfaces.link[parents]]
        links = np.array([fine.surfaces.links.index(n) for n in names])
        return self._jitter(prep.point[parents], links)

    def _jitter(self, points: np.ndarray, links: np.ndarray) -> np.ndarray:
        fine = self._fine
        moved = points + self._rng.normal(scale=JITTER, size=points.shape)
        out = np.empty(len(points), dtype=np.int64)
        for link in np.unique(links):
            members, tree = fine._trees[int(link)]
            rows = links == link
            out[rows] = members[tree.query(moved[rows])[1]]
        return out

    def update(self, q: ArrayLike, residual: ArrayLike, t: float | None = None) -> Localization:
        """The estimate at one more sample of the event (after ``start``).

        Args:
            q: (nq,) [rad]. residual: (nv,) [N·m], tared. t: the sample's time [s].
        """
        if not self._started:
            raise InvalidInputError("expected start(q, residual) before update")
        q, r = check_samples(self.model, q, residual, one=True)
        fine, prep = self._fine, self._prep
        score = self._mean + fine.penalty[self._particles]
        order = np.argsort(score)
        replace = max(int(REPLACE * self._count), 2)
        worst = order[-replace:]
        far = max(int(GLOBAL * replace), 1)
        near = replace - far
        parents = order[self._rng.integers(0, max(self._count // 5, 1), near)]
        pp = self._particles[parents]
        self._particles[worst[:near]] = self._jitter(fine.point[pp], fine.surfaces.link[pp])
        self._mean[worst[:near]] = self._mean[parents]
        coarse = prep.coarse
        chunk = coarse[(self._cursor + np.arange(far)) % len(coarse)]
        self._cursor = (self._cursor + far) % len(coarse)
        self._particles[worst[near:]] = self._around(chunk, prep, far)
        chi2, F = self._fit(q, r, self._particles)
        self._n += 1
        alpha = max(1.0 / self._n, FORGET)
        self._mean = (1.0 - alpha) * self._mean + alpha * chi2
        self._mean[worst[near:]] = chi2[worst[near:]]
        return self._record(q, r, t, chi2, F)

    def _record(self, q, r, t, chi2, F) -> Localization:
        fine = self._fine
        index, score = self._particles, self._mean + fine.penalty[self._particles]
        best = int(np.argmin(score))
        level = Found(fine, index, chi2[None], F[None], score)
        found = report([level], q[0], self._w, F[best], math.sqrt(chi2[best]),
                       rank=self._rank)  # fmt: skip
        self._t.append(len(self._t) if t is None else float(t))
        self._q.append(q[0])
        self._r.append(r[0])
        return found

    def summary(self) -> EventLocalization:
        """The event so far: the best particle's point, its force at the residual's peak,
        and its force at every sample since ``start``."""
        if not self._started:
            raise InvalidInputError("expected start(q, residual) before summary")
        fine = self._fine
        q, r = np.array(self._q), np.array(self._r)
        score = self._mean + fine.penalty[self._particles]
        best = int(np.argmin(score))
        candidate = int(self._particles[best])
        point, force, chi = track_point(fine, q, r, self._w, candidate)
        peak = int(np.argmax(np.linalg.norm(r * self._w, axis=1)))
        level = Found(fine, self._particles, self._mean[None], force[peak][None, None], score)
        F_local = np.linalg.solve(self._rotation(q[peak], candidate), force[peak])
        misfit = math.sqrt(float(np.mean(chi**2)))
        found = report([level], q[peak], self._w, F_local, misfit, rank=self._rank)
        times = np.array(self._t, dtype=float)
        if found.link is None:
            nan = np.full((len(q), 3), math.nan)
            track = SampleTrack(times, nan, nan.copy(), np.full(len(q), math.nan))
        else:
            track = SampleTrack(times, point, force, chi)
        return EventLocalization(
            found.link, found.point, found.point_local, found.force, misfit, found.spread,
            found.consistent, found.consistent_links, found.observable,
            float(np.linalg.norm(found.force)), peak, track,
        )  # fmt: skip

    def _rotation(self, q: np.ndarray, candidate: int) -> np.ndarray:
        pin.forwardKinematics(self.model, self._fine.data, q)
        return self._fine.data.oMi[int(self._fine.joint[candidate])].rotation
