"""The run of ``python -m ndo_pin demo``: the observer on the bundled arm with a hidden load.

The arm carries an unknown 1 kg payload at the tip and has Coulomb + viscous joint friction;
computed-torque control on the NOMINAL model (not compensated, so the observer only
watches) swings it through a slow motion. The NDO sees only q, q̇ and τ at 1 kHz and
estimates the lumped disturbance f_dis of eq. (3); both are sampled at the same instants.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ndo_pin.friction import JointFriction
from ndo_pin.sim.payload import Payload
from ndo_pin.sim.reference import SinusoidalReference
from ndo_pin.sim.scenarios import Scenario
from ndo_pin.sim.simulate import simulate

__all__ = ["DemoResult", "demo_scenario", "run_demo"]


class DemoResult(NamedTuple):
    """Samples of the demo run.

    Attributes:
        t: sample times t_k [s], (N,).
        f_dis: true disturbance at t_k as the nominal model sees it [N·m], (N, 3).
        f_hat: the observer's estimate at t_k [N·m], (N, 3).
    """

    t: np.ndarray
    f_dis: np.ndarray
    f_hat: np.ndarray


def demo_scenario(
    duration: float = 2.0, dt: float = 1e-3, gain: float = 50.0, payload_kg: float = 1.0
) -> Scenario:
    """The demo's case: 1 kg at the tip, joint friction, a 1.5 rad/s swing about a pose.

    Args:
        duration: simulated time [s].
        dt: sample period [s].
        gain: the paper's c.
        payload_kg: unknown tip payload [kg].
    """
    omega = 1.5 / (2.0 * np.pi)  # [Hz]
    return Scenario(
        name="demo",
        title=f"NDO demo, {payload_kg:g} kg payload + joint friction",
        reference=SinusoidalReference(
            offset=(0.0, 0.3, -0.4),
            amplitude=(0.6, 0.3, 0.4),
            frequency=(omega, omega, omega),
            phase=(0.0, 0.0, 0.0),
        ),
        payload=Payload(mass=payload_kg),
        friction=JointFriction(coulomb=(0.5, 0.8, 0.6), viscous=(0.3, 0.3, 0.3)),
        gain=gain,
        dt=dt,
        duration=duration,
    )


def run_demo(
    duration: float = 2.0, dt: float = 1e-3, gain: float = 50.0, payload_kg: float = 1.0
) -> DemoResult:
    """Simulate the demo and return the true and estimated disturbance (``demo_scenario``)."""
    result = simulate(demo_scenario(duration, dt, gain, payload_kg), compensate=False)
    return DemoResult(result.time, result.f_dis, result.f_hat)
