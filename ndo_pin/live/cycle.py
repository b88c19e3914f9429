"""What runs in a robot's control thread at every cycle: the callbacks, and their timing.

The callbacks take franky's arguments ``(state, dt, rel_time, abs_time, signal)``; of the
state they use ``time`` (a duration with ``to_msec()``, the robot's clock), ``q``, ``dq``
and ``tau_J`` (7-vectors). This module imports no robot library: ``ndo_pin.live.franka``
registers them on franky's motions.

Per cycle: read the state, ``estimator.step`` (observer and recorder), ``detector.update``
(contact detection), and in torque control the ``TorqueLaw``'s command through
``set_torque``. An exception never goes into the robot library's thread: it is kept in the
``CycleState`` for the waiting thread to raise. With a :class:`CycleProbe`, the callback
reads the clock between the parts (``time.perf_counter_ns``, about 0.1 µs a read) and
stores the splits in preallocated arrays: what ``ndo_pin.bench.live`` reports.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import numpy as np

__all__ = ["CycleProbe", "CycleState", "make_callbacks", "skipped_cycles"]


class CycleState:
    """What the control thread tells the waiting thread (plain attributes, set in place).

    Attributes:
        t: the robot's clock at the last cycle [s].
        t0: the clock at the first cycle of a torque motion [s], or ``None``.
        cycles: samples given to the estimator.
        held: the previous cycle's (t, q, q̇), when tau_J is delayed.
        f_hat: zeros [N·m], (nv,): what a command uses before the first estimate.
        error: the first exception a callback raised, or ``None``.
    """

    def __init__(self, nv: int = 7) -> None:
        self.t, self.t0, self.cycles = 0.0, None, 0
        self.error: BaseException | None = None
        self.held: tuple | None = None  # the previous (t, q, dq) with a delayed tau_J
        self.f_hat = np.zeros(nv)  # the command's f̂ before the first estimate


class CycleProbe:
    """Per-cycle costs [ns], preallocated: state read, step, detector, and the whole callback.

    Args:
        capacity: cycles kept (later ones are not timed).
        read_only: the callback only reads the state (the bare read, for comparison).
    """

    PARTS = ("read", "step", "detect", "total")

    def __init__(self, capacity: int, read_only: bool = False) -> None:
        self.ns = np.zeros((int(capacity), 4), dtype=np.int64)
        self.t = np.zeros(int(capacity))
        self.count = 0
        self.read_only = bool(read_only)

    def splits(self) -> dict[str, np.ndarray]:
        """Each part's cost per timed cycle [s], (count,)."""
        used = self.ns[: self.count] * 1e-9
        return {name: used[:, i] for i, name in enumerate(self.PARTS)}

    def lost(self) -> int:
        """Cycles the robot's clock skipped (steps over 1 ms between timed cycles)."""
        return skipped_cycles(self.t[: self.count])


def skipped_cycles(t: np.ndarray) -> int:
    """The robot's 1 ms cycles that fall between the stamps t (n,) [s] and none of them
    holds: every step over 1 ms, rounded to whole cycles, less the one it is."""
    steps = np.rint(np.diff(t) * 1e3)
    return int(np.sum(np.maximum(steps - 1.0, 0.0)))


def make_callbacks(
    state: CycleState,
    estimator: Any,
    detector: Any = None,
    law: Any = None,
    torque_motion: Any = None,
    probe: CycleProbe | None = None,
    delay: int = 0,
) -> tuple[Callable, Callable | None]:
    """(estimate, command): the per-cycle callbacks (module docstring); ``command`` is
    ``None`` without a ``law`` (a ``TorqueLaw``) and its ``torque_motion``.

    ``delay`` is how many cycles the reported ``tau_J`` lags the torque applied from the
    state's instant on: 0 for a Franka (its sensors measure the torque at that instant),
    1 for franky-sim (it reports the torque it applied over the step that just ended). With
    1, each cycle steps the estimator with the PREVIOUS cycle's (t, q, q̇) and this cycle's
    ``tau_J``, so each row holds the torque that acted over its interval, and the estimate
    comes one cycle later.
    """
    if delay not in (0, 1):
        raise ValueError(f"expected a torque delay of 0 or 1 cycles, got {delay!r}")
    step = estimator.step
    detect = None if detector is None else detector.update
    delayed = bool(delay)

    def estimate(robot, dt, rel_time, abs_time, signal) -> None:
        try:
            row = _row(state, robot, delayed)
            if row is not None:
                f_hat = step(*row)
                if detect is not None:
                    detect(row[0], f_hat)
                state.cycles += 1
        except BaseException as exc:  # never into the robot library's thread
            state.error = state.error or exc

    def command(robot, dt, rel_time, abs_time, signal) -> None:
        try:
            row = _row(state, robot, delayed)
            t, q, dq = state.held if delayed else row[:3]  # this cycle's, for the law
            if state.t0 is None:
                state.t0 = t
            f_hat = state.f_hat
            if row is not None:
                f_hat = step(*row)
                if detect is not None:
                    detect(row[0], f_hat)
                state.cycles += 1
            torque_motion.set_torque(law(law.row(t - state.t0), q, dq, f_hat))
        except BaseException as exc:
            state.error = state.error or exc

    if probe is not None:
        return _timed(state, step, detect, probe, delayed), None
    return estimate, (None if law is None else command)


def _row(state: CycleState, robot: Any, delayed: bool) -> tuple | None:
    """Read the state: the row (t [s], q, q̇, tau_J) to step, ``None`` on a delayed first cycle.

    With a delayed ``tau_J`` the row is the previous cycle's (t, q, q̇) with this cycle's
    torque, and this cycle's (t, q, q̇) waits in ``state.held``."""
    t = robot.time.to_msec() * 1e-3
    q, dq, tau = robot.q, robot.dq, robot.tau_J
    state.t = t
    if not delayed:
        return t, q, dq, tau
    held, state.held = state.held, (t, q, dq)
    return None if held is None else (*held, tau)


def _timed(state: CycleState, step, detect, probe: CycleProbe, delayed: bool) -> Callable:
    clock, ns, times, read_only = time.perf_counter_ns, probe.ns, probe.t, probe.read_only
    capacity = len(ns)

    def timed(robot, dt, rel_time, abs_time, signal) -> None:
        try:
            start = clock()
            row = _row(state, robot, delayed)
            read = clock()
            if row is None:
                return
            t = row[0]
            if read_only:
                stepped = detected = read
            else:
                f_hat = step(*row)
                stepped = clock()
                if detect is not None:
                    detect(t, f_hat)
                detected = clock()
            state.cycles += 1
            end = clock()
            i = probe.count
            if i < capacity:
                row = ns[i]
                row[0], row[1], row[2], row[3] = (read - start, stepped - read,
                                                  detected - stepped, end - start)  # fmt: skip
                times[i] = t
                probe.count = i + 1
        except BaseException as exc:
            state.error = state.error or exc

    return timed
