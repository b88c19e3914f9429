"""``ContactTracker``: a contact particle filter for one event, one sample at a time.

After Manuelli & Tedrake (IROS 2016): particles are candidate points (of the surfaces
sampled ``fit.FINE`` times closer); each carries a running mean of its per-sample χ² (over
the event's samples so far, then an exponential mean over the last ~1/``FORGET`` samples,
so that the early samples of a rising push do not dominate). At every sample all particles
are fitted (``ndo_pin.contact.kernel``); the worst ``REPLACE`` of them are replaced: most
by a jitter of the best ones (a random walk of two steps to one of the twelve nearest
candidates of the same link, a few millimetres each), which inherit their parent's mean.
The onset's small residual says little, so the particles start spread evenly over the
links, at random on each (seeding them about the best coarse candidates cost the onset's
sample half a millisecond; over 214 MuJoCo pushes its summaries named one more link right),
and a sweep begins: ``SWEEP`` candidates of the surfaces per sample (the whole arm in about
fifty samples, in random order), each scored by its excess over the best particle's χ² on
its sample; at the next sample (one of its own) every particle is seeded anew about the
sweep's best (and the best few of every link) and the particles' best ten, and the means
restart. A new sweep begins (after the one running) whenever ‖r/σ‖ has doubled since the
last: a contact first blamed on the wrong link is found again. The estimate of a sample is
the best particle (score = mean χ² + the depth penalty) with the force fitted at that sample.
"""

from __future__ import annotations

import copy
import math
import os
from typing import NamedTuple

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from ndo_pin.contact.event import track_point
from ndo_pin.contact.fit import check_sigma
from ndo_pin.contact.localize import check_samples, report, setup
from ndo_pin.contact.results import EventLocalization, Localization, SampleTrack
from ndo_pin.contact.search import PER_LINK, Found
from ndo_pin.contact.surfaces import ContactSurfaces
from ndo_pin.errors import InvalidInputError

__all__ = ["ContactTracker"]

FORGET = 0.002  # the running mean's least weight on a new sample (a memory of ~0.5 s at 1 kHz)
REPLACE = 0.15  # the fraction of the particles replaced per sample
SWEEP = 150  # candidates of the surfaces a sweep scores per sample (docs/contact.md: cost)
RESEED = 2.0  # the particles are seeded again when ‖r/σ‖ has grown by this factor
HISTORY = 4096  # samples of an event held before the history grows (4 s at 1 kHz)


class _Groups(NamedTuple):
    """Entries grouped by link: ``order`` sorts them by link, ``bounds`` (links + 1,) cut
    the sorted entries into the links' runs."""

    order: np.ndarray
    bounds: np.ndarray


def _groups(link: np.ndarray) -> _Groups:
    """The entries ``link`` (n,) grouped by link."""
    order = np.argsort(link, kind="stable")
    bounds = np.flatnonzero(np.diff(link[order])) + 1
    return _Groups(order, np.concatenate([[0], bounds, [len(link)]]))


def _best_per_link(score: np.ndarray, groups: _Groups, count: int) -> np.ndarray:
    """Indices of the ``count`` best scores and of the ``PER_LINK`` best of every group (one
    gather and a partition of each link's contiguous run: the reseed's sample stays short)."""
    best = [np.argpartition(score, min(count, len(score) - 1))[:count]]
    ranked = score[groups.order]
    for a, b in zip(groups.bounds[:-1], groups.bounds[1:], strict=True):
        if b - a > PER_LINK:
            best.append(groups.order[a + np.argpartition(ranked[a:b], PER_LINK)[:PER_LINK]])
        else:
            best.append(groups.order[a:b])
    return np.unique(np.concatenate(best))


class ContactTracker:
    """A contact particle filter, started at an event's onset and updated every sample.

    Make it once per arm (its constructor prepares the candidates, milliseconds) and call
    ``start`` at each event's onset: that begins a new event.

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
        self.model, shared, self._w = setup(model, surfaces, sigma, mu)
        # its own Pinocchio Data: a tracker in a robot's loop and a localize_event in
        # another thread may share the surfaces
        fine = shared.fine
        self._knn = fine.knn  # made once (a tenth of a second), kept by the shared level
        self._prep, self._fine = copy.copy(shared), copy.copy(fine)
        self._prep.data, self._fine.data = self.model.createData(), self.model.createData()
        self._to_fine = self._nearest_fine()
        self._groups = _groups(self._prep.surfaces.link)
        self._fine_groups = _groups(self._fine.surfaces.link)
        self._sweep = np.random.default_rng(seed).permutation(len(self._prep.surfaces))
        self._count = particles
        self._rng = np.random.default_rng(seed)
        self._rank: dict[int, int] = {}
        # every sample of the event, [t, q, r] a row, for summary: reused from event to event
        # (lists of arrays freed at the next onset cost it a tenth of a millisecond)
        self._history = np.empty((HISTORY, 1 + self.model.nq + self.model.nv))
        self._started = False

    def set_sigma(self, sigma: float | ArrayLike | None) -> None:
        """The residual's noise per joint [N·m] (a number or (nv,); ``DEFAULT_SIGMA`` if
        None) from the next ``start`` on: cheap, unlike a new tracker (tenths of a second)."""
        self._w = check_sigma(sigma, self.model.nv)
        self._rank.clear()

    def _nearest_fine(self) -> np.ndarray:
        """The fine candidate nearest each candidate of the surfaces, on the same link."""
        prep, fine = self._prep, self._fine
        links = np.array([fine.surfaces.links.index(n) for n in prep.surfaces.links])
        links = links[prep.surfaces.link]
        nearest = np.empty(len(links), dtype=np.int64)
        for link in np.unique(links):
            members, tree = fine._trees[int(link)]
            rows = links == link
            nearest[rows] = members[tree.query(prep.point[rows])[1]]
        return nearest

    def start(self, q: ArrayLike, residual: ArrayLike, t: float | None = None) -> Localization:
        """Seed the particles on the first sample of an event (the detector's onset).

        Args:
            q: (nq,) [rad]. residual: (nv,) [N·m], tared. t: the sample's time [s].
        """
        q, r = check_samples(self.model, q, residual, one=True)
        J = self._fine.jacobians(q, self._w)
        blocks = self._fine.blocks(q, r, self._w, J)
        self._rank = self._fine.ranks(q[0], self._w, J[0])  # the joints' ranks at this pose
        self._particles = self._seeded(self._count)
        chi2, F = self._fine.fit(blocks, self._particles)
        chi2, F = chi2[0], F[0]
        self._mean, self._n = chi2.copy(), 1
        self._seed_norm = float(np.linalg.norm(r[0] * self._w))
        self._cursor = 0  # a sweep over the whole arm begins (-1: none running)
        self._again = False  # another is to begin when this one ends
        self._excess = np.full(len(self._prep.surfaces), np.inf)
        self._kept = 0  # the event's samples held in self._history (kept between events)
        self._started = True
        return self._record(q, r, t, chi2, F)

    def _seeded(self, count: int) -> np.ndarray:
        """``count`` fine candidates spread evenly over the links, at random on each."""
        groups = self._fine_groups
        start, size = groups.bounds[:-1], np.diff(groups.bounds)
        link = np.arange(count) % len(size)
        at = start[link] + (self._rng.random(count) * size[link]).astype(np.int64)
        return groups.order[at]

    def _hop(self, index: np.ndarray, hops: int = 2) -> np.ndarray:
        """Random walks of ``hops`` steps on the neighbour table (fine candidates)."""
        knn = self._knn
        for _ in range(hops):
            index = knn[index, self._rng.integers(0, knn.shape[1], len(index))]
        return index

    def update(self, q: ArrayLike, residual: ArrayLike, t: float | None = None) -> Localization:
        """The estimate at one more sample of the event (after ``start``).

        Args:
            q: (nq,) [rad]. residual: (nv,) [N·m], tared. t: the sample's time [s].
        """
        if not self._started:
            raise InvalidInputError("expected start(q, residual) before update")
        q, r = check_samples(self.model, q, residual, one=True)
        norm = float(np.linalg.norm(r[0] * self._w))
        score = self._mean + self._fine.penalty[self._particles]
        if norm > RESEED * self._seed_norm:
            # the push has grown: what the onset's small residual said is outweighed; a
            # new sweep over the whole arm begins, after the one running (restarting it
            # at every doubling of a rising push would never let one finish)
            self._seed_norm, self._again = norm, True
        if self._cursor < 0 and self._again:
            self._cursor, self._again = 0, False
        if self._cursor >= len(self._sweep):
            self._reseed(score)  # a sample of its own: none pays for a sweep's step too
        else:
            order = np.argsort(score)
            replace = max(int(REPLACE * self._count), 2)
            worst = order[-replace:]
            parents = order[self._rng.integers(0, max(self._count // 5, 1), replace)]
            self._particles[worst] = self._hop(self._particles[parents])
            self._mean[worst] = self._mean[parents]
        blocks = self._fine.blocks(q, r, self._w)
        chi2, F = self._fine.fit(blocks, self._particles)
        chi2, F = chi2[0], F[0]
        self._n += 1
        alpha = max(1.0 / self._n, FORGET)
        self._mean = (1.0 - alpha) * self._mean + alpha * chi2
        if self._cursor >= 0:
            self._look(blocks, chi2)
        return self._record(q, r, t, chi2, F)

    def _reseed(self, score: np.ndarray) -> None:
        """Every particle anew, about the sweep's best (and the best few of every link) and
        the particles' best ten; the means restart at this sample."""
        seeds = _best_per_link(self._excess, self._groups, max(self._count // 6, 4))
        kept = self._particles[np.argsort(score)[:10]]
        roots = np.concatenate([kept, self._to_fine[seeds]])
        self._particles = self._hop(np.resize(roots, self._count), hops=1)
        self._cursor = -1  # the sweep is done
        self._n = 0

    def _look(self, blocks: tuple, chi2: np.ndarray) -> None:
        """One step of a sweep: the next ``SWEEP`` candidates of the surfaces scored on this
        sample, by their excess over the best particle's χ² on it (once it has seen every
        candidate, the next sample reseeds: ``_reseed``)."""
        prep = self._prep
        chunk = self._sweep[self._cursor : self._cursor + SWEEP]
        self._cursor += SWEEP
        now, _ = prep.fit(blocks, chunk)
        best = int(np.argmin(self._mean + self._fine.penalty[self._particles]))
        bar = chi2[best] + self._fine.penalty[self._particles[best]]
        self._excess[chunk] = now[0] + prep.penalty[chunk] - bar

    def _record(self, q, r, t, chi2, F) -> Localization:
        fine = self._fine
        index, score = self._particles, self._mean + fine.penalty[self._particles]
        best = int(np.argmin(score))
        level = Found(fine, index, chi2[None], F[None], score)
        found = report([level], q[0], self._w, F[best], math.sqrt(chi2[best]),
                       rank=self._rank)  # fmt: skip
        n = self._kept
        if n == len(self._history):  # a long event: twice the room (rare, and amortized)
            grown = np.empty((2 * n, *self._history.shape[1:]))
            grown[:n] = self._history
            self._history = grown
        row = self._history[n]
        row[0] = n if t is None else float(t)
        row[1 : 1 + len(q[0])] = q[0]
        row[1 + len(q[0]) :] = r[0]
        self._kept = n + 1
        return found

    def summary(self) -> EventLocalization:
        """The event so far: the best particle's point, its force at the residual's peak,
        and its force at every sample since ``start`` (from the thread that updates it: the
        samples are kept in one array that the next ``start`` reuses)."""
        if not self._started:
            raise InvalidInputError("expected start(q, residual) before summary")
        fine = self._fine
        rows = self._history[: self._kept]
        nq = self.model.nq
        times, q, r = rows[:, 0].copy(), rows[:, 1 : 1 + nq].copy(), rows[:, 1 + nq :].copy()
        score = self._mean + fine.penalty[self._particles]
        best = int(np.argmin(score))
        candidate = int(self._particles[best])
        point, force, chi = track_point(fine, q, r, self._w, candidate)
        peak = int(np.argmax(np.linalg.norm(r * self._w, axis=1)))
        level = Found(fine, self._particles, self._mean[None], force[peak][None, None], score)
        F_local = np.linalg.solve(self._rotation(q[peak], candidate), force[peak])
        misfit = math.sqrt(float(np.mean(chi**2)))
        found = report([level], q[peak], self._w, F_local, misfit, rank=self._rank)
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
