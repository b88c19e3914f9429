"""A current-driven UR5 recorded as ur_rtde writes it: the drive-gain tests' data (cached).

The TRUE robot differs from example-robot-data's UR5 per body (mass ±15 %, COM ±2 cm,
inertia ±20 %), has rotor inertias U(0.05, 0.3) kg·m², Coulomb friction U(1, 4) N·m (velocity
scale 0.05 rad/s), viscous U(0.5, 2) N·m·s/rad and offsets U(−0.5, 0.5) N·m. Its drives make
τ = k_true ∘ (i − i₀) with k_true 6–18 % off the nominal gains per joint (``GAIN_ERROR``).
The RTDE stream runs at 500 Hz on the controller's clock (regular stamps), with 1 %
repeated messages, currents with 10 mA noise, a 2 mA quantum and a constant offset i₀,
encoders of 1e-5 rad and velocity noise of 3e-3 rad/s.

Runs (computed torque on the URDF at 500 Hz, multi-sines up to 0.8 Hz): trajectory A, 20 s,
with the wrists turning widely about a pose that tilts wrist_2's axis (the calibration),
unloaded and carrying 2.8 kg; trajectory B, 10 s, unloaded, carrying 1.5 kg and 4 kg, and
unloaded again started 0.83 s later with other noise (held out). Every run is written as
RTDE CSV into one folder and read back with ``read_log``.
"""

from __future__ import annotations

import tempfile
import warnings
from functools import lru_cache
from pathlib import Path

import numpy as np
import pinocchio as pin
from _robots import perturbed_inertias

import ndo_pin
from ndo_pin.logs import LogCleaningWarning, read_log
from ndo_pin.sim import MultiSineReference, Payload, Scenario, simulate
from ndo_pin.sim.current_recording import record_currents

ROBOT = "ur5"
FRAME = "tool0"
NOMINAL = np.array([10.0, 10.0, 8.0, 4.0, 4.0, 4.0])  # [N·m/A], the maker's stated gains
GAIN_ERROR = np.array([0.08, 0.14, 0.11, 0.18, 0.06, -0.12])  # k_true / nominal − 1
K_TRUE = NOMINAL * (1.0 + GAIN_ERROR)
CURRENT_OFFSET = np.array([0.03, -0.05, 0.02, 0.01, -0.02, 0.015])  # [A]
MID = (0.0, -1.4, 1.4, -1.6, -1.57, 0.0)
MID_A = (0.0, -1.4, 1.4, -0.9, -1.57, 0.0)  # wrist_2's axis tilted: gravity loads it
LOADS = {  # name -> (mass [kg], COM in tool0's axes [m])
    "calibration": (2.8, (0.01, -0.02, 0.06)),
    "light": (1.5, (0.0, 0.03, 0.05)),
    "heavy": (4.0, (-0.02, 0.01, 0.08)),
}
SHIFT = 0.83  # [s]: the second unloaded run of B starts this much later
DURATION = 10.0  # [s]
RATE = 500.0  # [Hz], an e-Series RTDE stream
GAIN = 20.0  # momentum observer gain [1/s]


@lru_cache(maxsize=1)
def nominal() -> pin.Model:
    return ndo_pin.load_model(ROBOT)


@lru_cache(maxsize=1)
def true_ur5(seed: int = 7) -> tuple[pin.Model, ndo_pin.JointFriction]:
    rng = np.random.default_rng(seed)
    model = nominal()
    true = perturbed_inertias(model, rng)
    true.armature = rng.uniform(0.05, 0.3, 6)
    friction = ndo_pin.JointFriction(
        rng.uniform(1.0, 4.0, 6),
        rng.uniform(0.5, 2.0, 6),
        rng.uniform(-0.5, 0.5, 6),
        velocity_scale=0.05,
    )
    return true, friction


CALIBRATION = (0.6, 0.35, 0.4, 1.2, 1.2, 1.2)  # [rad]: trajectory A turns the wrists widely
HELD_OUT = (0.6, 0.35, 0.4, 0.8, 0.8, 0.8)  # [rad]: trajectory B


def reference(seed: int, shift=0.0, amplitudes=HELD_OUT, mid=MID) -> MultiSineReference:
    """Four sines per joint (0.2–0.8 Hz) around MID; ``shift`` [s] starts it later."""
    rng = np.random.default_rng(seed)
    h = np.arange(1, 5)
    frequency = np.tile(0.2 * h, (6, 1))
    amplitude = np.outer(amplitudes, 1.0 / h)
    amplitude = amplitude * rng.uniform(0.6, 1.0, (6, 4)) / 1.6
    phase = rng.uniform(0, 2 * np.pi, (6, 4)) + 2 * np.pi * frequency * shift
    return MultiSineReference(
        mid,
        tuple(map(tuple, amplitude)),
        tuple(map(tuple, frequency)),
        tuple(map(tuple, phase)),
    )


def payload(name: str) -> Payload:
    mass, com = LOADS[name]
    moment = mass * 0.08**2 / 6.0  # an 8 cm cube
    return Payload(mass, FRAME, com, (moment,) * 3)


def run(path: Path, seed: int, trajectory: int, *, load: str | None = None, shift=0.0):
    """One closed-loop run of the true UR5, written as RTDE CSV at ``path``, read back."""
    model = nominal()
    true, friction = true_ur5()
    a = trajectory == 1  # the calibration's
    M = np.diag(pin.crba(model, model.createData(), np.array(MID)))
    scale = (M + 0.3) / M
    scenario = Scenario(
        robot=model,
        plant_model=true,
        friction=friction,
        payload=None if load is None else payload(load),
        reference=reference(trajectory, shift, *((CALIBRATION, MID_A) if a else (HELD_OUT, MID))),
        kp=tuple(400.0 * scale),
        kd=tuple(40.0 * scale),
        dt=2e-3,
        duration=2 * DURATION if a else DURATION,
        transient=0.0,
        velocity_noise=5e-4,
        seed=seed,
    )
    result = simulate(scenario, compensate=False, observers=[])
    record_currents(
        result,
        model,
        path,
        torque_constant=K_TRUE,
        nominal_constant=NOMINAL,
        current_offset=CURRENT_OFFSET,
        current_noise=0.01,
        current_resolution=2e-3,
        rate=RATE,
        jitter=0.0,
        repeat_probability=0.01,
        encoder_resolution=1e-5,
        velocity_noise=3e-3,
        start=1000.0 + 37.0 * seed,
        seed=seed,
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", LogCleaningWarning)
        return read_log(path)


@lru_cache(maxsize=1)
def folder() -> Path:
    return Path(tempfile.mkdtemp(prefix="ndo_pin_current_"))


@lru_cache(maxsize=1)
def logs() -> dict:
    """The runs by name (module docstring), each also a file ``<name>.csv`` in ``folder()``."""
    plan = {
        "a_unloaded": dict(seed=41, trajectory=1),
        "a_loaded": dict(seed=42, trajectory=1, load="calibration"),
        "b_unloaded": dict(seed=43, trajectory=2),
        "b_light": dict(seed=44, trajectory=2, load="light"),
        "b_heavy": dict(seed=45, trajectory=2, load="heavy"),
        "b_unloaded_again": dict(seed=46, trajectory=2, shift=SHIFT),
    }
    return {name: run(folder() / f"{name}.csv", **spec) for name, spec in plan.items()}


def nominal_gains() -> ndo_pin.DriveGains:
    return ndo_pin.DriveGains.from_nominal(nominal().names[1:], NOMINAL)


def observe(log, gains):
    observer = ndo_pin.MomentumObserver(nominal(), gain=GAIN)
    return ndo_pin.estimate(observer, log.with_drive_gains(gains))
