"""The live-localize section of ``python -m ndo_pin bench``: the callback with the tracker in it.

Against franky-sim, as ``live --sim --localize`` runs: the momentum observer at K = 20 on
the FR3's URDF, a ``ContactDetector`` whose quiet second starts 0.25 s into the hold, and
``LiveEstimator(localize=True)``, whose ``ContactTracker`` follows every event sample by
sample inside franky's callback. franky-sim pushes the arm ``pushes`` times at points of its
surface (links 5, 6, 7 and the hand, 15–25 N for 0.3–0.4 s, 1.2 s apart). The whole
callback is timed at every cycle (``ndo_pin.live.cycle.CycleProbe``) and its p50 / p99 / max
are given apart for the cycles inside a detected event (the tracker runs) and outside (the
detector alone), with the cycles the robot's clock skipped. The events' summaries are
computed after the hold (``LiveEstimator.finish``), not in the callback.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ndo_pin.bench.live import robot_model, stats

__all__ = ["LocalizeBench", "bench_live_localize", "format_live_localize"]

GAIN = 20.0  # [1/s]: the K ``live --localize`` runs at (ndo_pin.cli.gains)
SPACING = 1.2  # [s] from one push to the next: the held arm settles in about a second


class LocalizeBench(NamedTuple):
    """Per-cycle costs [s] of the whole callback, (p50, p99, max), inside and outside the
    detected events; ``cycles`` timed, ``lost`` (skipped by the robot's clock); ``pushed``
    and ``found`` (events, each overlapping a push) and ``on_link`` (found on the pushed
    body)."""

    duration: float
    cycles: int
    lost: int
    inside_cycles: int
    inside: tuple[float, float, float]
    outside: tuple[float, float, float]
    pushed: int
    found: int
    on_link: int


def bench_live_localize(pushes: int = 10, seed: int = 0) -> LocalizeBench:
    """Hold franky-sim's FR3 while it is pushed ``pushes`` times (module docstring)."""
    from ndo_pin.live.franka import Franka
    from ndo_pin.live.simserver import TORQUE_DELAY, SimServer

    with SimServer() as sim:
        return _measure(sim, Franka(sim.host, torque_delay=TORQUE_DELAY), pushes, seed)


def _measure(sim, franka, count: int, seed: int) -> LocalizeBench:
    import ndo_pin
    from ndo_pin.live import LiveEstimator
    from ndo_pin.live.cycle import CycleProbe
    from ndo_pin.live.localizing import prepare_localizing, surfaces_for
    from ndo_pin.live.surface_pushes import body_of, surface_pushes
    from ndo_pin.residual.detector import ContactDetector

    model = robot_model(franka)
    geometry, surfaces = surfaces_for(model)
    prepare_localizing(model)  # the tracker's pieces now, not in the callback
    observer = ndo_pin.MomentumObserver(model, GAIN)
    observer.compile()
    duration = 2.0 + count * SPACING + 1.0
    now = franka.robot.state.time.to_msec() * 1e-3  # the robot's clock
    detector = ContactDetector(model.nv, quiet=(now + 0.25, now + 1.25), threshold=1.0)
    capacity = int((duration + 2.0) * 1000)
    estimator = LiveEstimator(observer, capacity=capacity, detector=detector, localize=True)
    planned = surface_pushes(count, geometry, surfaces, franka.pose(), start=now + 2.0,
                             spacing=SPACING, duration=(0.3, 0.4), force=(15.0, 25.0),
                             bodies=("link5", "link6", "link7", "hand"), seed=seed)  # fmt: skip
    sim.schedule(planned)
    probe = CycleProbe(capacity)
    tracked = _Tracked(estimator.detector, capacity)
    franka.hold(estimator, duration, probe=probe)
    contacts = estimator.finish().contacts
    t, total = probe.t[: probe.count], probe.splits()["total"]
    inside = np.isin(t, tracked.times())
    found = on_link = 0
    for push in planned:
        hits = [c for c in contacts if push.start - 0.01 <= c.start <= push.start + push.duration]
        found += bool(hits)
        on_link += bool(hits) and hits[0].link is not None and body_of(hits[0].link) == push.body
    return LocalizeBench(duration, probe.count, probe.lost(), int(inside.sum()),
                         stats(total[inside]), stats(total[~inside]), len(planned), found,
                         on_link)  # fmt: skip


class _Tracked:
    """Which samples the tracker ran on: the times [s] at which the localizing detector's
    ``update`` left an estimate (``current``), in a preallocated array (the detector's own
    ``update`` wrapped on this one object: the bench's, not the library's, instrument)."""

    def __init__(self, localizing, capacity: int) -> None:
        self._t = np.full(capacity, np.nan)
        self._count = 0
        update = localizing.update

        def tracked(t: float, f_hat: np.ndarray) -> int:
            code = update(t, f_hat)
            if localizing.current is not None and self._count < len(self._t):
                self._t[self._count] = t
                self._count += 1
            return code

        localizing.update = tracked

    def times(self) -> np.ndarray:
        return self._t[: self._count]


def format_live_localize(b: LocalizeBench) -> str:
    """A few lines for the bench output [µs]."""
    lines = [
        f"live-localize: franky-sim FR3, momentum observer K = {GAIN:g}, LiveEstimator"
        f"(localize=True), {b.duration:g} s: {b.cycles} cycles, {b.lost} lost; {b.found} of"
        f" {b.pushed} pushes detected, {b.on_link} on the pushed link",
        f"  {'whole callback [µs]':<42}{'p50':>8}{'p99':>8}{'max':>9}",
    ]
    for label, (p50, p99, top) in (
        (f"inside the events (tracker; {b.inside_cycles} cycles)", b.inside),
        ("outside them (detector only)", b.outside),
    ):
        lines.append(f"  {label:<42}{p50 * 1e6:8.1f}{p99 * 1e6:8.1f}{top * 1e6:9.1f}")
    return "\n".join(lines)
