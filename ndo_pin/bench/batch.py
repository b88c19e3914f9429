"""The batch section of ``python -m ndo_pin bench``: ``estimate`` against the update loop.

The log: N samples at 1 kHz of the Panda with its fingers locked (nv = 7), each joint on a
sinusoid inside its limits with its exact velocity, and smooth torques; the numbers do not
depend on the physics, only on N and nv. "loop" is what a user writes without
``estimate``: reset at the first sample, then ``update(q[k], dq[k], tau[k−1], dt[k])`` for
every k. After a warm-up (numba's compiled filters are loaded from their cache, or compiled,
by a short run first) the two run alternately ``repeat`` times and the best time of each is
kept, so a burst of load on the machine does not decide the ratio; they must agree to 1e-12.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ndo_pin import timing
from ndo_pin.checks import integer
from ndo_pin.estimation import estimate
from ndo_pin.logs import JointLog, model_joint_names
from ndo_pin.models.loading import load_model
from ndo_pin.observers.linear_dob import LinearDisturbanceObserver
from ndo_pin.observers.momentum import MomentumObserver
from ndo_pin.observers.nonlinear import NonlinearDisturbanceObserver

__all__ = ["OBSERVERS", "BatchBench", "bench_batch", "format_batch", "synthetic_log"]

OBSERVERS = {
    "ndo": lambda model: NonlinearDisturbanceObserver(model, 100.0),
    "momentum": lambda model: MomentumObserver(model, 45.0),
    "dob": lambda model: LinearDisturbanceObserver(model, 45.0),
}


class BatchBench(NamedTuple):
    """One observer's times over the log [s] and the largest difference [N·m]."""

    observer: str
    samples: int
    nv: int
    loop_s: float
    batch_s: float
    max_difference: float

    @property
    def speedup(self) -> float:
        """loop / batch."""
        return self.loop_s / self.batch_s


def synthetic_log(model, samples: int, dt: float = 1e-3) -> JointLog:
    """Sinusoids inside the joint limits (exact q̇), smooth torques; ``samples`` rows."""
    t = np.arange(samples) * dt
    low, high = model.lowerPositionLimit, model.upperPositionLimit
    centre, amplitude = (low + high) / 2, 0.3 * (high - low) / 2
    omega = 2 * np.pi * (0.2 + 0.05 * np.arange(model.nv))
    phase = omega * t[:, None]
    q = centre + amplitude * np.sin(phase)
    dq = amplitude * omega * np.cos(phase)
    tau = 5.0 * np.sin(0.5 * phase + 1.0)
    return JointLog(t=t, q=q, dq=dq, tau=tau, joint_names=model_joint_names(model))


def _loop(observer, log: JointLog) -> np.ndarray:
    q, dq, tau, dt = log.q, log.dq, log.tau, np.diff(log.t).tolist()
    observer.reset(q[0], dq[0])
    out = np.empty((len(log), q.shape[1]))
    out[0] = observer.estimate
    update = observer.update
    for k in range(1, len(log)):
        out[k] = update(q[k], dq[k], tau[k - 1], dt[k - 1])
    return out


def bench_batch(
    samples: int = 10**6,
    robot: str = "panda_arm",
    observers=("ndo", "momentum"),
    repeat: int = 2,
) -> list[BatchBench]:
    """Time ``estimate`` and the update loop on one synthetic log (module docstring).

    Raises:
        InvalidInputError: ``samples`` not an integer >= 2 (estimate needs two).
    """
    samples = integer("samples", samples, 2)
    model = load_model(robot)
    log = synthetic_log(model, samples)
    rows = []
    for name in observers:
        estimate(OBSERVERS[name](model), log.rows(0, 2000))  # warm-up: numba cache
        loop_s = batch_s = np.inf
        for _ in range(max(1, int(repeat))):
            seconds, reference = timing.wall(lambda name=name: _loop(OBSERVERS[name](model), log))
            loop_s = min(loop_s, seconds)
            seconds, batch = timing.wall(lambda name=name: estimate(OBSERVERS[name](model), log))
            batch_s, batch = min(batch_s, seconds), batch.f_hat
        difference = float(np.abs(batch - reference).max())
        rows.append(BatchBench(name, samples, model.nv, loop_s, batch_s, difference))
    return rows


def format_batch(rows: list[BatchBench], robot: str = "panda_arm") -> str:
    """A few lines for the bench output."""
    lines = [f"batch estimate vs update loop, {rows[0].samples:,} samples, {robot} (best of each):"]
    for r in rows:
        lines.append(
            f"  {r.observer:<9} loop {r.loop_s:7.2f} s | estimate {r.batch_s:6.2f} s |"
            f" {r.speedup:4.1f}x faster | max |Δf̂| = {r.max_difference:.1e} N·m"
        )
    return "\n".join(lines)
