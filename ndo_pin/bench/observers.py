"""The six observers' cost per update in units of one ``pin.aba`` call (``bench --only
observers``), and the number of gains each asks a user to set.

Every observer runs ``update`` at its default gains on one fixed sample (``ndo_pin.timing``),
interleaved with ABA on the same model, best of ``repeat`` batches; "compiled" is the same
after ``compile()`` (what ``LiveEstimator`` uses), where the observer has a compiled update.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pinocchio as pin

from ndo_pin import timing
from ndo_pin.observers.filtered import FilteredDynamicsObserver
from ndo_pin.observers.kalman import KalmanDisturbanceObserver
from ndo_pin.observers.linear_dob import LinearDisturbanceObserver
from ndo_pin.observers.momentum import MomentumObserver
from ndo_pin.observers.nonlinear import NonlinearDisturbanceObserver
from ndo_pin.observers.sliding_mode import SlidingModeObserver

__all__ = ["GAINS", "OBSERVERS", "ObserverCost", "bench_observers", "format_observers"]

OBSERVERS = {
    "NDO": NonlinearDisturbanceObserver,
    "momentum": MomentumObserver,
    "DOB Q²": LinearDisturbanceObserver,
    "sliding-mode": SlidingModeObserver,
    "Kalman": KalmanDisturbanceObserver,
    "Kalman steady": lambda model: KalmanDisturbanceObserver(model, steady=True),
    "filtered dynamics": FilteredDynamicsObserver,
}
GAINS = {
    "NDO": "1 (c)",
    "momentum": "1 (K)",
    "DOB Q²": "2 (ω, order)",
    "sliding-mode": "2 (ω, L; T₁ T₂ S₁ S₂ follow)",
    "Kalman": "2 (σ_v, r)",
    "Kalman steady": "2 (σ_v, r) + design dt",
    "filtered dynamics": "1 (ω)",
}
"""The settings a user must choose for each (the rest have defaults that do not need tuning)."""


class ObserverCost(NamedTuple):
    """One model's costs: aba [µs per call]; per observer [µs per update] in NumPy and
    compiled (``nan`` where there is no compiled update)."""

    model: str
    nv: int
    aba_us: float
    numpy_us: dict[str, float]
    compiled_us: dict[str, float]


def bench_observers(model: pin.Model, name: str, number: int = 2000, repeat: int = 7):
    """Time every observer of ``OBSERVERS`` on ``model`` (its label ``name``)."""
    q, dq, tau = timing.sample(model)
    timers, compiled = {"aba": timing.aba_timer(model, q, dq, tau)}, set()
    for label, make in OBSERVERS.items():
        for fast in (False, True):
            observer = make(model)
            if fast and not observer.compile():
                continue
            observer.reset(q, dq)
            key = f"{label} compiled" if fast else label
            compiled |= {label} if fast else set()
            timers[key] = timing.timer(
                "update(q, dq, tau, dt)", update=observer.update, q=q, dq=dq, tau=tau, dt=1e-3
            )
    us = timing.best_us(timers, number, repeat)
    numpy_us = {label: us[label] for label in OBSERVERS}
    fast_us = {label: us.get(f"{label} compiled", np.nan) for label in OBSERVERS}
    return ObserverCost(str(name), model.nv, us["aba"], numpy_us, fast_us)


def format_observers(rows: list[ObserverCost]) -> str:
    """A Markdown table: per model and observer, µs and × one ABA, NumPy and compiled."""
    lines = [
        "| model | observer | gains to set | update [µs] | × aba | compiled [µs] | × aba |",
        "|---|---|---|---|---|---|---|",
    ]
    for row in rows:
        for label in OBSERVERS:
            numpy_us, fast_us = row.numpy_us[label], row.compiled_us[label]
            fast = "—" if np.isnan(fast_us) else f"{fast_us:.2f} | {fast_us / row.aba_us:.1f}×"
            fast = fast if "|" in fast else f"{fast} | —"
            lines.append(
                f"| {row.model} (aba {row.aba_us:.2f} µs) | {label} | {GAINS[label]} |"
                f" {numpy_us:.2f} | {numpy_us / row.aba_us:.1f}× | {fast} |"
            )
    return "\n".join(lines)
