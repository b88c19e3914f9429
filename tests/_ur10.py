"""Messy UR10 logs, as a real UR10e run: the payload tests' held-out data (cached per session).

example-robot-data has no UR10e; its "ur10" has the same kinematics and masses of the same
order. The TRUE robot differs from the URDF per body (mass ±15 %, COM ±2 cm, inertia ±20 %),
has rotor inertias U(0.1, 0.5) kg·m², Coulomb friction U(2, 6) N·m with a velocity scale of
0.05 rad/s, viscous U(1, 4) N·m·s/rad and offsets U(−1, 1) N·m. The driver logs at 100 Hz
with 1 ms jitter, torque as K·i with per-joint gains, current noise and quantisation and
constant offsets, encoders of 1e-5 rad and velocity noise. The excitation moves the last
wrist joint by only ±0.03 rad, so ``identify`` cannot excite the wrist body's parameters
(the ones the payload adds to).

Runs (computed torque on the URDF, multi-sines up to 0.8 Hz): four 12 s free-motion runs
for ``identify``; a 12 s run carrying 2.805 kg at ``tool0`` (held out); an unloaded run of
the same trajectory started 1.37 s later, with other jitter and noise (``baseline=``).
"""

from __future__ import annotations

import warnings
from functools import lru_cache

import numpy as np
import pinocchio as pin
from _robots import perturbed_inertias

import ndo_pin
from ndo_pin.logs import LogCleaningWarning
from ndo_pin.logs import record as record_log
from ndo_pin.sim import MultiSineReference, Payload, Scenario, simulate

FRAME = "tool0"
MASS = 2.805  # [kg], the UR10e load
COM = (0.01, -0.02, 0.06)  # [m] in tool0's axes
VELOCITY_SCALE = 0.05  # [rad/s], the plant's Coulomb scale
MID = (0.0, -1.3, 1.5, -1.8, -1.57, 0.0)
AMPLITUDE = (0.35, 0.25, 0.3, 0.4, 0.4, 0.03)  # [rad]: the last wrist joint barely moves
SHIFT = 1.37  # [s]: the baseline run starts this much later on the same trajectory
DURATION = 12.0  # [s]
GAIN = 20.0  # momentum observer gain [1/s] (100 Hz log)
RATE = 100.0  # [Hz]
TORQUE_CONSTANT = (13.0, 13.0, 9.5, 4.6, 4.6, 4.6)  # [N·m/A]
TORQUE_OFFSET = (0.4, -0.7, 0.3, 0.2, -0.15, 0.1)  # [N·m]


@lru_cache(maxsize=1)
def nominal() -> pin.Model:
    return ndo_pin.load_model("ur10")


@lru_cache(maxsize=1)
def true_ur10(seed: int = 5) -> tuple[pin.Model, ndo_pin.JointFriction]:
    rng = np.random.default_rng(seed)
    model = nominal()
    true = perturbed_inertias(model, rng)
    true.armature = rng.uniform(0.1, 0.5, 6)
    friction = ndo_pin.JointFriction(
        rng.uniform(2.0, 6.0, 6),
        rng.uniform(1.0, 4.0, 6),
        rng.uniform(-1.0, 1.0, 6),
        velocity_scale=VELOCITY_SCALE,
    )
    return true, friction


def reference(seed: int, shift: float = 0.0) -> MultiSineReference:
    """Four sines per joint (0.2–0.8 Hz) around MID; ``shift`` [s] starts it later."""
    rng = np.random.default_rng(seed)
    h = np.arange(1, 5)
    frequency = np.tile(0.2 * h, (6, 1))
    amplitude = np.outer(AMPLITUDE, 1.0 / h) * rng.uniform(0.6, 1.0, (6, 4)) / 1.6
    phase = rng.uniform(0, 2 * np.pi, (6, 4)) + 2 * np.pi * frequency * shift
    return MultiSineReference(
        MID,
        tuple(map(tuple, amplitude)),
        tuple(map(tuple, frequency)),
        tuple(map(tuple, phase)),
    )


def payload(mass: float = MASS) -> Payload:
    moment = mass * 0.08**2 / 6.0  # an 8 cm cube
    return Payload(mass, FRAME, COM, (moment,) * 3)


def run(seed: int, *, trajectory: int | None = None, shift: float = 0.0, load=None, jitter=1e-3):
    """A closed-loop run of the true UR10 logged by the messy 100 Hz driver, cleaned."""
    model = nominal()
    true, friction = true_ur10()
    M = np.diag(pin.crba(model, model.createData(), np.array(MID)))
    scale = (M + 0.3) / M
    scenario = Scenario(
        robot=model,
        plant_model=true,
        friction=friction,
        payload=load,
        reference=reference(seed if trajectory is None else trajectory, shift),
        kp=tuple(400.0 * scale),
        kd=tuple(40.0 * scale),
        dt=2e-3,
        duration=DURATION,
        transient=0.0,
        velocity_noise=2e-3,
        seed=seed,
    )
    result = simulate(scenario, compensate=False, observers=[])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", LogCleaningWarning)
        return record_log(
            result,
            model,
            rate=RATE,
            jitter=jitter,
            repeat_probability=0.01,
            encoder_resolution=1e-5,
            velocity_noise=3e-3,
            torque_offset=TORQUE_OFFSET,
            torque_constant=TORQUE_CONSTANT,
            current_noise=0.01,
            current_resolution=2e-3,
            seed=seed,
        ).cleaned()


@lru_cache(maxsize=1)
def logs() -> dict:
    """{"free": [4 logs], "loaded": log, "unloaded": log (same trajectory, 1.37 s later)}."""
    return {
        "free": [run(seed) for seed in (21, 22, 23, 24)],
        "loaded": run(30, load=payload()),
        "unloaded": run(31, trajectory=30, shift=SHIFT, jitter=1.5e-3),
    }


def observe(model, log, friction=None):
    observer = ndo_pin.MomentumObserver(model, gain=GAIN, friction=friction)
    return ndo_pin.estimate(observer, log)


@lru_cache(maxsize=1)
def identified():
    """``identify`` on the four free-motion runs, v_s chosen from the data (the default)."""
    return ndo_pin.identify(nominal(), logs()["free"])
