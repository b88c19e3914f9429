"""Seeded logs of the true Panda (tests/_robots.py), simulated in closed loop by the engine.

The reference is a multi-sine around a mid pose (5 harmonics of 0.2 Hz per joint, seeded
phases and amplitudes, up to ~1.5 rad/s), tracked by computed torque on the NOMINAL model
while the TRUE robot, its friction, an optional payload and contacts move. The gains are per
joint, kp = ω²·(M_jj + 0.3)/M_jj and kd = 2ω·(M_jj + 0.3)/M_jj with ω = 20 rad/s and M_jj
the URDF's mass matrix at MID: the URDF's last joint is about 40× lighter than the true one
with its rotors (0.05–0.3 kg·m²; asserted in notebook 05, the same true robot), and gains
in acceleration units scaled by the URDF's M would otherwise let the wrist stick in its
Coulomb friction. Velocity noise (2e-3 rad/s) is in the
controller's feedback; the log is the realistic recorder's (``ndo_pin.logs.record``, 1 kHz):
velocity noise 2e-3 rad/s, encoder quantum 1e-5 rad, torque noise 0.05 N·m (as current),
torque offsets U(−0.2, 0.2) N·m (the robot's: the same in every log), 0.2 % of the
messages repeated (dropped by ``cleaned``).
"""

from __future__ import annotations

import warnings
from functools import lru_cache

import numpy as np
import pinocchio as pin
from _robots import VELOCITY_SCALE, panda, true_panda

import ndo_pin
from ndo_pin.logs import LogCleaningWarning
from ndo_pin.logs import record as record_log
from ndo_pin.sim import ContactForce, MultiSineReference, Scenario, simulate

MID = (0.0, -0.3, 0.0, -1.9, 0.0, 1.7, 0.8)
TORQUE_OFFSET = np.random.default_rng(0).uniform(-0.2, 0.2, 7)  # [N·m]: the robot's, every log


def multisine(seed: int, base: float = 0.2, harmonics: int = 5, amplitude: float = 0.3):
    """Σ_h (A_h/h) sin(2π h f0 t + φ_h) per joint around MID, A_h ~ U(0.5, 1)·amplitude."""
    rng = np.random.default_rng(seed)
    phase = rng.uniform(0, 2 * np.pi, (7, harmonics))
    gain = rng.uniform(0.5, 1.0, (7, harmonics)) * amplitude
    h = np.arange(1, harmonics + 1)
    return MultiSineReference(
        offset=MID,
        amplitude=tuple(map(tuple, gain / h)),
        frequency=tuple(map(tuple, np.tile(base * h, (7, 1)))),
        phase=tuple(map(tuple, phase)),
    )


def _gains():
    model = panda()
    diagonal = np.diag(pin.crba(model, model.createData(), np.array(MID)))
    scale = (diagonal + 0.3) / diagonal
    return tuple(400.0 * scale), tuple(40.0 * scale)


def record(
    true,
    friction,
    duration,
    seed,
    *,
    payload=None,
    contacts=(),
    dq_noise=2e-3,
    tau_noise=0.05,
    quantum=1e-5,
    repeats=0.002,
):
    """A closed-loop run of the true robot, logged by ``ndo_pin.logs.record`` and cleaned."""
    nominal = panda()
    kp, kd = _gains()
    scenario = Scenario(
        name="test",
        robot=nominal,
        plant_model=true,
        friction=friction,
        payload=payload,
        contacts=tuple(contacts),
        reference=multisine(seed),
        kp=kp,
        kd=kd,
        dt=1e-3,
        duration=duration,
        transient=0.0,
        velocity_noise=dq_noise,
        seed=seed,
    )
    run = simulate(scenario, compensate=False, observers=[])
    offset = TORQUE_OFFSET if tau_noise else 0.0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", LogCleaningWarning)  # the repeats, dropped on purpose
        return record_log(
            run,
            nominal,
            encoder_resolution=quantum,
            velocity_noise=dq_noise,
            torque_offset=offset,
            current_noise=tau_noise,
            repeat_probability=repeats,
            seed=seed,
        ).cleaned()


def observe(model, log, friction=None, gain=100.0):
    """``ndo_pin.estimate`` of a momentum observer told the friction, on a log."""
    return ndo_pin.estimate(ndo_pin.MomentumObserver(model, gain=gain, friction=friction), log)


def push(link, start, seed, force=60.0, duration=0.3):
    """A push of ``force`` [N] on panda_link<link> over [start, start + duration), at the
    point ``push_link<link>`` (8 cm off the joint axis, tests/_robots.py), along the
    direction normal to the joint axis and the lever at the reference pose of ``start``
    (the run ``seed``'s), so that joint <link> itself feels it."""
    model = panda()
    data = model.createData()
    q = multisine(seed).sample(start)[0]
    pin.forwardKinematics(model, data, q)
    pin.updateFramePlacements(model, data)
    point = data.oMf[model.getFrameId(f"push_link{link}")].translation
    joint = data.oMi[model.getJointId(f"panda_joint{link}")]
    direction = np.cross(joint.rotation[:, 2], point - joint.translation)
    wrench = np.concatenate([force * direction / np.linalg.norm(direction), np.zeros(3)])
    return ContactForce(f"push_link{link}", tuple(wrench), start, start + duration)


@lru_cache(maxsize=1)
def identified_panda():
    """The true Panda identified from 20 s of free motion (seed 1), 10 s held out (seed 2);
    cached: the identification and residual tests share it."""
    true, friction = true_panda()
    fit = record(true, friction, 20.0, seed=1)  # 20 s at 1 kHz, multi-sine up to 1 Hz
    held = record(true, friction, 10.0, seed=2)  # another multi-sine, never fitted
    return ndo_pin.identify(panda(), fit, validate=[held], velocity_scale=VELOCITY_SCALE)
