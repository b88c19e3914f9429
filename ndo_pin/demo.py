"""The run of ``python -m ndo_pin demo``: the observer on the bundled arm with a hidden load.

The arm carries an unknown 1 kg payload at the tip and has Coulomb + viscous joint friction;
a PD + gravity controller on the NOMINAL model swings it through a slow motion. The NDO sees
only q, q̇ and τ at 1 kHz and estimates the lumped disturbance f_dis of eq. (3).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pinocchio as pin

from ndo_pin.friction import JointFriction
from ndo_pin.models.loading import load_model
from ndo_pin.observers.nonlinear import NonlinearDisturbanceObserver
from ndo_pin.sim.payload import Payload
from ndo_pin.sim.plant import Plant

__all__ = ["DemoResult", "run_demo"]


class DemoResult(NamedTuple):
    """Samples of the demo run.

    Attributes:
        t: sample times [s], (N,).
        f_dis: true disturbance as the nominal model sees it [N·m], (N, 3).
        f_hat: the observer's estimate [N·m], (N, 3).
    """

    t: np.ndarray
    f_dis: np.ndarray
    f_hat: np.ndarray


def run_demo(
    duration: float = 2.0, dt: float = 1e-3, gain: float = 50.0, payload_kg: float = 1.0
) -> DemoResult:
    """Simulate the demo and return the true and estimated disturbance.

    Args:
        duration: simulated time [s].
        dt: sample period [s].
        gain: the paper's c.
        payload_kg: unknown tip payload [kg].
    """
    nominal = load_model("arm3r")
    data = nominal.createData()
    plant = Plant(
        nominal,
        payload=Payload(mass=payload_kg),
        friction=JointFriction(coulomb=(0.5, 0.8, 0.6), viscous=(0.3, 0.3, 0.3)),
    )
    observer = NonlinearDisturbanceObserver(nominal, gain=gain)
    start = np.array([0.0, 0.3, -0.4])
    plant.reset(start, np.zeros(3))
    observer.reset(plant.q, plant.dq)
    times, truth, estimates = [], [], []
    for k in range(round(duration / dt)):
        t = k * dt
        q_des = start + np.array([0.6, 0.3, 0.4]) * np.sin(1.5 * t)
        q, dq = plant.q, plant.dq
        tau = pin.computeGeneralizedGravity(nominal, data, q) + 200.0 * (q_des - q) - 30.0 * dq
        truth.append(plant.disturbance(tau))  # f_dis over the interval now starting
        plant.step(tau, dt)
        estimates.append(observer.update(plant.q, plant.dq, tau, dt))
        times.append(t + dt)
    return DemoResult(np.array(times), np.array(truth), np.array(estimates))
