"""The live section of ``python -m ndo_pin bench``: the per-cycle cost inside franky's callback.

Against franky-sim (``ndo_pin.live.simserver``, its own process) through franky: a hold of
``duration`` seconds of robot time with the full pipeline in the callback (state read,
``LiveEstimator.step`` with the momentum observer K = 45 on the FR3's URDF and its
recorder, ``ContactDetector.update``), each part timed with ``time.perf_counter_ns``
(``ndo_pin.live.cycle.CycleProbe``), then a hold of ``bare`` seconds whose callback only
reads the state, then the same step and detector in a tight loop over the recorded samples
(no robot: warm caches), which shows how much of the callback's cost is Python running
cold once a millisecond rather than the work itself. Percentiles p50 / p99 / max over every
cycle. The goal on a Franka's 1 ms cycle: p99 ≤ 100 µs and max ≤ 500 µs for the whole
callback. What franky does before and after the callback (libfranka's state conversion,
sending the command) is not in it.
"""

from __future__ import annotations

import tempfile
from pathlib import Path
from typing import NamedTuple

import numpy as np

__all__ = ["LiveBench", "bench_live", "format_live", "robot_model", "stats"]


class LiveBench(NamedTuple):
    """Per-cycle costs [s] of the parts (name -> (p50, p99, max)), cycles timed and lost;
    ``bare``: the read-only callback's; ``warm``: step and detector in a tight loop."""

    duration: float
    cycles: int
    lost: int
    parts: dict[str, tuple[float, float, float]]
    bare_cycles: int
    bare: tuple[float, float, float]
    warm: tuple[float, float, float]


def stats(x: np.ndarray) -> tuple[float, float, float]:
    """(p50, p99, max) of x (NaN for none)."""
    if len(x) == 0:
        return (np.nan, np.nan, np.nan)
    return float(np.percentile(x, 50)), float(np.percentile(x, 99)), float(x.max())


def bench_live(duration: float = 60.0, bare: float = 10.0, franka=None) -> LiveBench:
    """Time the callback's parts over ``duration`` [s], the bare read over ``bare`` [s].

    Args:
        duration: robot time of the full pipeline [s].
        bare: robot time of the read-only callback [s].
        franka: a connected ``ndo_pin.live.franka.Franka``; if omitted, franky-sim is
            started for the section and stopped after it.
    """
    from ndo_pin.live.franka import Franka
    from ndo_pin.live.simserver import TORQUE_DELAY, SimServer

    if franka is not None:
        return _measure(franka, duration, bare)
    with SimServer() as sim:
        return _measure(Franka(sim.host, torque_delay=TORQUE_DELAY), duration, bare)


def _measure(franka, duration: float, bare: float) -> LiveBench:
    import ndo_pin
    from ndo_pin.live import LiveEstimator
    from ndo_pin.live.cycle import CycleProbe
    from ndo_pin.residual.detector import ContactDetector

    model = robot_model(franka)
    capacity = int((duration + 2.0) * 1000)
    estimator = LiveEstimator(ndo_pin.MomentumObserver(model, 45.0), capacity=capacity)
    detector = ContactDetector(model.nv, quiet=1.0)
    probe = CycleProbe(capacity)
    franka.hold(estimator, duration, detector=detector, probe=probe)
    splits = probe.splits()
    warm = _warm(model, estimator.finish().log)
    unused = LiveEstimator(ndo_pin.MomentumObserver(model, 45.0), capacity=2)
    reads = CycleProbe(int(bare * 1000) + 2000, read_only=True)
    franka.hold(unused, bare, probe=reads)  # the callback only reads: unused stays empty
    return LiveBench(
        duration,
        probe.count,
        probe.lost(),
        {name: stats(values) for name, values in splits.items()},
        reads.count,
        stats(reads.splits()["read"]),
        stats(warm),
    )


def robot_model(franka):
    """The connected robot's own URDF (``franka.urdf``) as a ``pinocchio.Model``."""
    import ndo_pin

    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "fr3.urdf"
        path.write_text(franka.urdf, encoding="utf-8")
        return ndo_pin.load_model(str(path))


def _warm(model, log) -> np.ndarray:
    """Step and detector on the log's rows in a tight loop [s] per sample (after 200)."""
    import time

    import ndo_pin
    from ndo_pin.live import LiveEstimator
    from ndo_pin.residual.detector import ContactDetector

    estimator = LiveEstimator(ndo_pin.MomentumObserver(model, 45.0), capacity=len(log))
    detector = ContactDetector(model.nv, quiet=1.0)
    clock = time.perf_counter_ns
    costs = np.zeros(len(log), dtype=np.int64)
    t, q, dq, tau = log.t, log.q, log.dq, log.tau
    with estimator.running():
        for i in range(len(log)):
            start = clock()
            detector.update(t[i], estimator.step(t[i], q[i], dq[i], tau[i]))
            costs[i] = clock() - start
    return costs[200:] * 1e-9


def format_live(bench: LiveBench) -> str:
    """The section's table [µs]."""
    labels = {
        "read": "state read (time, q, dq, tau_J)",
        "step": "LiveEstimator.step (observer, recorder)",
        "detect": "ContactDetector.update",
        "total": "whole callback",
    }
    lines = [
        f"live: franky-sim FR3 (7 joints), momentum observer K = 45, {bench.duration:g} s:"
        f" {bench.cycles} cycles, {bench.lost} lost",
        f"  {'per cycle [µs]':<42}{'p50':>8}{'p99':>8}{'max':>9}",
    ]
    for name, (p50, p99, top) in bench.parts.items():
        lines.append(f"  {labels[name]:<42}{p50 * 1e6:8.1f}{p99 * 1e6:8.1f}{top * 1e6:9.1f}")
    p50, p99, top = bench.bare
    lines.append(
        f"  {'bare state read (a callback doing only it)':<42}{p50 * 1e6:8.1f}{p99 * 1e6:8.1f}"
        f"{top * 1e6:9.1f}   ({bench.bare_cycles} cycles)"
    )
    p50, p99, top = bench.warm
    lines.append(
        f"  {'step + detector in a warm loop (no robot)':<42}{p50 * 1e6:8.1f}{p99 * 1e6:8.1f}"
        f"{top * 1e6:9.1f}"
    )
    lines.append("  goal for the whole callback: p99 <= 100 µs, max <= 500 µs")
    return "\n".join(lines)
