"""The timing harness of ``python -m ndo_pin bench`` and of the observer comparison.

Per-call costs of a few microseconds are at the mercy of other processes on a 2-core
machine, so every measurement here: uses one fixed sample (the cost of an update does not
depend on the values), compiles the call into timeit's own loop (no lambda per call), warms
up with one batch, interleaves the batches of everything timed together (a burst of load
then slows one batch of each rather than every batch of one), and keeps the best batch.
"""

from __future__ import annotations

import math
import time
import timeit
from collections.abc import Callable, Mapping
from typing import TypeVar

import numpy as np
import pinocchio as pin

from ndo_pin.errors import InvalidInputError

__all__ = ["aba_timer", "best_us", "sample", "timer", "wall"]

T = TypeVar("T")


def sample(model: pin.Model, seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A sample near the neutral pose: q (nq,) [rad], q̇ (nv,) [rad/s], τ (nv,) [N·m]."""
    rng = np.random.default_rng(seed)
    q = pin.normalize(model, pin.neutral(model) + 0.1 * rng.standard_normal(model.nq))
    return q, 0.1 * rng.standard_normal(model.nv), rng.standard_normal(model.nv)


def timer(statement: str, **namespace: object) -> timeit.Timer:
    """A timer of ``statement`` (e.g. ``"update(q, dq, tau, dt)"``) over ``namespace``."""
    return timeit.Timer(statement, globals=dict(namespace))


def aba_timer(model: pin.Model, q: np.ndarray, dq: np.ndarray, tau: np.ndarray) -> timeit.Timer:
    """A timer of one ``pin.aba`` call on ``model`` at the sample: the unit costs are quoted in."""
    return timer(
        "aba(model, data, q, dq, tau)",
        aba=pin.aba, model=model, data=model.createData(), q=q, dq=dq, tau=tau,
    )  # fmt: skip


def best_us(timers: Mapping[str, timeit.Timer], number: int, repeat: int) -> dict[str, float]:
    """Best batch of each timer, in µs per call: one warm-up batch, then ``repeat``
    interleaved batches of ``number`` calls.

    Raises:
        InvalidInputError: ``number`` or ``repeat`` below 1.
    """
    if number < 1 or repeat < 1:
        raise InvalidInputError(f"expected number, repeat >= 1, got {number!r}, {repeat!r}")
    for each in timers.values():
        each.timeit(number)  # warm-up: caches, lazily allocated Data, CPU clock ramp
    best = dict.fromkeys(timers, math.inf)
    for _ in range(repeat):
        for label, each in timers.items():
            best[label] = min(best[label], each.timeit(number))
    return {label: seconds / number * 1e6 for label, seconds in best.items()}


def wall(call: Callable[[], T]) -> tuple[float, T]:
    """Wall time of one call [s], and what it returned: for runs of seconds (a certificate, a
    batch estimate) where one call is the measurement and its result is checked or reported."""
    start = time.perf_counter()
    value = call()
    return time.perf_counter() - start, value
