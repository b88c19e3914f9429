"""The observers on a moving 7-DOF arm as a real driver logs it (simulated: there is no real
free-motion Panda log in this repository).

The nominal Panda (``arms.panda_arm``) tracks a seeded multi-sine around a mid pose (five
harmonics of 0.2 Hz per joint, up to about 1 rad/s) by computed torque, with a constant
wrench at the tip from ``T_ON`` on; the run is logged by ``ndo_pin.logs.record`` as a robot's
driver would: 1 kHz with 0.1 ms jitter, velocity noise 2e-3 rad/s, encoder quantum 1e-5 rad,
torque noise 0.05 N·m, 0.2 % of the messages repeated (dropped by ``cleaned``). Each
observer runs over the log (``estimate``); the measure is the RMS of f̂ − f_dis per joint
after ``T_FROM`` (the truth is the log's f_dis).
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping

import numpy as np

from ndo_pin.comparison.arms import Arm
from ndo_pin.estimation import estimate
from ndo_pin.logs import LogCleaningWarning
from ndo_pin.logs import record as record_log
from ndo_pin.observers.base import ObserverFactory
from ndo_pin.sim import ContactForce, MultiSineReference, Scenario, simulate

__all__ = ["moving_arm_errors", "recorded_log"]

MID = (0.0, -0.3, 0.0, -1.9, 0.0, 1.7, 0.8)  # [rad]
WRENCH = (8.0, -4.0, -10.0, 0.4, -0.2, 0.1)  # [N, N·m] world-aligned at the tip
T_ON, T_FROM = 1.0, 1.5  # [s]


def recorded_log(arm: Arm, duration: float = 4.0, seed: int = 0):
    """The messy log of the run (module docstring), with its f_dis."""
    rng = np.random.default_rng(seed)
    h = np.arange(1, 6)
    gain = rng.uniform(0.5, 1.0, (7, 5)) * 0.3 / h
    reference = MultiSineReference(
        offset=MID,
        amplitude=tuple(map(tuple, gain)),
        frequency=tuple(map(tuple, np.tile(0.2 * h, (7, 1)))),
        phase=tuple(map(tuple, rng.uniform(0.0, 2.0 * np.pi, (7, 5)))),
    )
    scenario = Scenario(
        name="recorded", robot=arm.model, reference=reference, dt=1e-3, duration=duration,
        transient=0.0, tip_frame=arm.frame, seed=seed,
        contacts=(ContactForce(arm.frame, WRENCH, start=T_ON),),
    )  # fmt: skip
    run = simulate(scenario, compensate=False, observers=[])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", LogCleaningWarning)  # the repeats, dropped on purpose
        log = record_log(
            run, arm.model, jitter=1e-4, encoder_resolution=1e-5, velocity_noise=2e-3,
            current_noise=0.05, repeat_probability=0.002, seed=seed,
        )  # fmt: skip
        return log.cleaned()


def moving_arm_errors(
    arm: Arm, observers: Mapping[str, ObserverFactory], duration: float = 4.0, seed: int = 0
) -> dict[str, np.ndarray]:
    """Label -> RMS of f̂ − f_dis per joint after ``T_FROM`` [N·m], (nv,)."""
    log = recorded_log(arm, duration, seed)
    late = log.t >= T_FROM
    errors = {}
    for label, make in observers.items():
        f_hat = estimate(make(arm.model), log).f_hat
        errors[label] = np.sqrt(np.mean((f_hat[late] - log.f_dis[late]) ** 2, axis=0))
    return errors
