"""The contact section of ``python -m ndo_pin bench``: what localizing a push costs.

On the Panda with its fingers locked (nv = 7, ``contact_surfaces`` at 1 cm): ``events``
synthetic events, each a push at a random candidate of the surfaces sampled apart (4.3 mm)
on links 4 to the hand,
10–25 N inside the friction cone, rising and falling over 0.5 s at 1 kHz, as residual
J_pᵀF plus a real Panda's momentum-residual noise (σ = 0.08/0.08/0.06/0.04/0.004/0.008/0.013
N·m). Timed per event: ``localize`` on the event's peak sample (every candidate), the whole
``localize_event`` (the per-event summary from a log); one ``ContactTracker`` (300
particles) for all events, as ``LiveEstimator``'s detector keeps one, started at each event's
first sample and updated at every later one with the garbage collector held off over all of
them, as a live run holds it (per sample: median, p99, max), and its ``summary``; and the
compiled cone fit alone. The surfaces are
made, and numba's kernel loaded, before any timing. Wall-clock times on a loaded machine are
longer than the CPU's: both are reported.
"""

from __future__ import annotations

import time
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from ndo_pin.contact import ContactTracker, contact_surfaces, localize, localize_event
from ndo_pin.contact.cone import cone_edges
from ndo_pin.live.gc_hold import gc_held
from ndo_pin.models.loading import load_model

__all__ = ["ContactBench", "bench_contact", "format_contact"]

SIGMA = np.array([0.08, 0.08, 0.06, 0.04, 0.004, 0.008, 0.013])  # [N·m]
POSE = np.array([0.0, -0.4, 0.0, -2.0, 0.0, 1.8, 0.8])


class ContactBench(NamedTuple):
    """Costs [s] (wall clock; ``cpu`` CPU time for the same calls: ``cpu_event_s`` the
    process's per event, ``cpu_update_*`` the calling thread's per sample, median, p99, max,
    which a stall of the machine does not lengthen)."""

    events: int
    samples: int
    candidates: int
    surfaces_s: float
    localize_s: float
    event_s: float
    event_max_s: float
    update_s: float
    update_p99_s: float
    update_max_s: float
    start_s: float
    start_max_s: float
    summary_s: float
    cpu_event_s: float
    cpu_update_s: float
    cpu_update_p99_s: float
    cpu_update_max_s: float
    right: float
    fit_s: float


def _events(model, truth, count: int, samples: int, rng):
    data = model.createData()
    out = []
    for _ in range(count):
        q = POSE + rng.normal(scale=0.2, size=7)
        k = int(rng.integers(len(truth)))
        pin.computeJointJacobians(model, data, q)
        J = pin.getJointJacobian(model, data, int(truth.joint[k]), pin.LOCAL)
        p = truth.point[k]
        G = cone_edges(truth.normal[k][None], 0.5)[0]
        F = G.T @ rng.dirichlet(np.ones(8))
        F *= rng.uniform(10.0, 25.0) / np.linalg.norm(F)
        profile = np.sin(np.linspace(0.0, np.pi, samples)) ** 2
        r = np.outer(profile, (J[:3] - pin.skew(p) @ J[3:]).T @ F)
        r += rng.normal(size=r.shape) * SIGMA
        out.append((np.tile(q, (samples, 1)), r, truth.links[int(truth.link[k])]))
    return out


def bench_contact(events: int = 20, samples: int = 500, seed: int = 0) -> ContactBench:
    """Time the contact section (see the module's docstring)."""
    model = load_model("panda_arm")
    clock, cpu = time.perf_counter, time.process_time
    start = clock()
    surfaces = contact_surfaces(model)
    made = clock() - start
    truth = contact_surfaces(model, spacing=0.0043)
    truth = truth.subset(np.flatnonzero(truth.joint >= 4))  # links 1-3: no point to time
    rng = np.random.default_rng(seed)
    pushes = _events(model, truth, events, samples, rng)
    q, r, _ = pushes[0]
    localize_event(model, q, r, sigma=SIGMA, surfaces=surfaces)  # warm-up: numba, fine level
    single, whole, right, cpu_event = [], [], 0, []
    for q, r, link in pushes:
        peak = int(np.argmax(np.linalg.norm(r / SIGMA, axis=1)))
        t0 = clock()
        localize(model, q[peak], r[peak], sigma=SIGMA, surfaces=surfaces)
        single.append(clock() - t0)
        t0, c0 = clock(), cpu()
        found = localize_event(model, q, r, sigma=SIGMA, surfaces=surfaces)
        whole.append(clock() - t0)
        cpu_event.append(cpu() - c0)
        right += found.link == link
    starts, updates, cpu_updates, summaries = _track(model, surfaces, pushes, samples)
    fit_s = _fit_cost(model, surfaces, pushes[0])
    u, c = np.array(updates), np.array(cpu_updates)
    return ContactBench(
        events, samples, len(surfaces), made, float(np.median(single)), float(np.median(whole)),
        float(np.max(whole)), float(np.median(u)), float(np.percentile(u, 99)), float(u.max()),
        float(np.median(starts)), float(np.max(starts)), float(np.median(summaries)),
        float(np.median(cpu_event)), float(np.median(c)), float(np.percentile(c, 99)),
        float(c.max()), right / events, fit_s,
    )  # fmt: skip


def _track(model, surfaces, pushes, samples: int):
    """One ``ContactTracker`` through every event, as a ``LocalizingDetector`` runs it: made
    and run once before the timing, then started at each event's onset and updated at every
    later sample, all inside one ``gc_held`` (a live run holds the collector off for the
    whole run; a collection just before an event would leave its first samples cold). Per
    sample: wall-clock and this thread's CPU time [s]; ``summary`` per event."""
    thread = time.thread_time
    tracker = ContactTracker(model, surfaces=surfaces, sigma=SIGMA)
    q, r, _ = pushes[0]
    tracker.start(q[0], r[0])
    tracker.update(q[1], r[1])
    first = samples // 20  # the detector's onset: a few percent of the peak
    starts, updates, cpu_updates, summaries = [], [], [], []
    with gc_held():
        for q, r, _ in pushes:
            t0 = time.perf_counter()
            tracker.start(q[first], r[first])
            starts.append(time.perf_counter() - t0)
            for i in range(first + 1, samples - first):
                t0, c0 = time.perf_counter(), thread()
                tracker.update(q[i], r[i])
                cpu_updates.append(thread() - c0)
                updates.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            tracker.summary()
            summaries.append(time.perf_counter() - t0)
    return starts, updates, cpu_updates, summaries


def _fit_cost(model, surfaces, push, repeat: int = 5) -> float:
    """The compiled cone fit alone [s] per candidate and sample: every candidate on 16
    samples, best of ``repeat``."""
    from ndo_pin.contact.localize import setup

    _, prep, w = setup(model, surfaces, SIGMA, 0.5)
    q, r, _ = push
    rows = np.linspace(0, len(q) - 1, 16).astype(int)
    blocks = prep.blocks(q[rows], r[rows], w)
    index = np.arange(len(surfaces))
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        prep.fit(blocks, index)
        best = min(best, time.perf_counter() - t0)
    return best / (len(index) * len(rows))


def format_contact(b: ContactBench) -> str:
    """A few lines for the bench output."""
    ms = 1e3
    return "\n".join([
        f"contact localization, panda_arm, {b.candidates:,} candidates at 1 cm,"
        f" {b.events} events of {b.samples} samples (1 kHz):",
        f"  surfaces {b.surfaces_s * ms:.0f} ms (once per model) | localize one sample"
        f" {b.localize_s * ms:.1f} ms | cone fit {b.fit_s * 1e9:.0f} ns per candidate and sample",
        f"  localize_event (per-event summary) median {b.event_s * ms:.1f} ms, max"
        f" {b.event_max_s * ms:.1f} ms (CPU {b.cpu_event_s * ms:.1f} ms); right link"
        f" {100 * b.right:.0f} %",
        f"  ContactTracker per sample median {b.update_s * ms:.2f} ms, p99"
        f" {b.update_p99_s * ms:.2f} ms, max {b.update_max_s * ms:.2f} ms (CPU"
        f" {b.cpu_update_s * ms:.2f} / {b.cpu_update_p99_s * ms:.2f} /"
        f" {b.cpu_update_max_s * ms:.2f} ms)",
        f"  ContactTracker start median {b.start_s * ms:.2f} ms, max {b.start_max_s * ms:.2f}"
        f" ms | summary {b.summary_s * ms:.1f} ms",
    ])  # fmt: skip
