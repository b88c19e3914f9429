"""Recorded logs of a Panda held still and touched by hand, as messy as the real one (issue 17).

The plant is the "true" Panda of tests/_robots.py (seed 12: masses ±15 %, COM ±2 cm, inertia ±20 %;
no rotor inertia: a joint torque sensor sits after the rotors), so the nominal URDF's
gravity is off by a few N·m on the shoulder and elbow joints (the static model error). Its
joint friction is stiction-like: Coulomb levels U(0.5, 0.8) N·m in the ``"band"`` form
(v_s = 0.01 rad/s), so a joint pushed by a touch stays near where it slid to and the
holding controller's extra torque (up to the Coulomb level) is left in the residual after
the touch, creeping back over seconds.

The arm is held at a pose as a Franka holds one: joint impedance on the nominal model,
K (q_d − q) + D (q̇_d − q̇) + C q̇ + G, diagonal K = ω² (M_jj + 0.3) and D = 2ω (M_jj + 0.3) at
the pose (ω = 10 rad/s: a soft hold, as a user touching the arm would set). Until issue 17's
last round the hold was computed torque with the same diagonal, whose M(q)·K_p·e coupling
left torques on joints that friction held still, which no Franka hold asks for
(docs/identification.md §6). Touches: one link at a time (uniform over
links 1–7), 0.3–0.7 s long, 1.5–4 s apart, a constant force at the link's ``push_link``
point, tangent to the circle about the joint's axis and tilted towards the axis by up to
45° (random sign and tilt), scaled so that the largest joint
torque it causes at the held pose is U(1, 17) N·m. The recorder logs the motor torque as a
joint torque sensor would: 200 Hz with 0.5 ms jitter, 55 % of the rows repeating the
previous message (dropped by ``cleaned``), 0.02 N·m noise, 0.01 N·m quantum, a constant
bias U(−0.3, 0.3) N·m, encoders of 1e-5 rad, velocity noise 1e-3 rad/s.
"""

from __future__ import annotations

import warnings
from typing import NamedTuple

import numpy as np
import pinocchio as pin
from _robots import panda, true_panda

from ndo_pin.friction import JointFriction
from ndo_pin.logs import LogCleaningWarning, record
from ndo_pin.sim import ContactForce, MultiSineReference, Scenario, simulate
from ndo_pin.sim.controller import JointImpedanceController

POSE = (0.0, -0.3, 0.0, -1.9, 0.0, 1.7, 0.8)
QUIET = 3.0  # [s] before the first touch (the hold settles in the first second)
RATE, REPEATS = 200.0, 0.55
OMEGA = 10.0  # [rad/s] of the hold


class Touch(NamedTuple):
    """A touch: [start, end) [s], the link (1–7), the largest joint torque it causes [N·m]."""

    start: float
    end: float
    link: int
    size: float


class TouchLog(NamedTuple):
    log: object  # the cleaned JointLog
    touches: tuple[Touch, ...]
    duration: float


def _still(nv: int) -> MultiSineReference:
    zeros = ((0.0,),) * nv
    return MultiSineReference(offset=POSE, amplitude=zeros, frequency=((1.0,),) * nv, phase=zeros)


def _touches(seed: int, duration: float) -> tuple[list[ContactForce], list[Touch]]:
    rng = np.random.default_rng(seed)
    model = panda()
    data = model.createData()
    q = np.array(POSE)
    pin.forwardKinematics(model, data, q)
    pin.updateFramePlacements(model, data)
    forces, touches = [], []
    start = QUIET + rng.uniform(0.0, 1.0)
    while start < duration - 1.5:
        link, length = int(rng.integers(1, 8)), rng.uniform(0.3, 0.7)
        frame = f"push_link{link}"
        joint = data.oMi[model.getJointId(f"panda_joint{link}")]
        axis = joint.rotation[:, 2]
        tangent = np.cross(axis, data.oMf[model.getFrameId(frame)].translation - joint.translation)
        tangent /= np.linalg.norm(tangent)
        tilt = rng.uniform(-np.pi / 4, np.pi / 4)  # out of the plane normal to the axis
        direction = rng.choice([-1.0, 1.0]) * (np.cos(tilt) * tangent + np.sin(tilt) * axis)
        jacobian = pin.computeFrameJacobian(
            model, data, q, model.getFrameId(frame), pin.LOCAL_WORLD_ALIGNED
        )
        unit = jacobian[:3].T @ direction  # joint torques of 1 N
        size = rng.uniform(1.0, 17.0)
        force = direction * size / np.abs(unit).max()
        forces.append(ContactForce(frame, (*force, 0.0, 0.0, 0.0), start, start + length))
        touches.append(Touch(start, start + length, link, size))
        start += length + rng.uniform(1.5, 4.0)
    return forces, touches


def touch_log(seed: int, duration: float = 30.0) -> TouchLog:
    """A recorded log of the held Panda touched (module docstring), seeded."""
    rng = np.random.default_rng(seed + 1000)
    nominal = panda()
    true, _ = true_panda(12)  # its gravity is off by 2.8 and −2.5 N·m on joints 2 and 4 here
    true = pin.Model(true)
    true.armature = np.zeros(true.nv)  # a torque sensor sits after the rotors: it never sees them
    nv = nominal.nv
    friction = JointFriction(
        coulomb=rng.uniform(0.5, 0.8, nv),
        viscous=rng.uniform(0.2, 1.0, nv),
        form="band",
        velocity_scale=1e-2,
    )
    inertia = np.diag(pin.crba(nominal, nominal.createData(), np.array(POSE))) + 0.3
    hold = JointImpedanceController(nominal, OMEGA**2 * inertia, 2 * OMEGA * inertia)
    forces, touches = _touches(seed, duration)
    scenario = Scenario(
        name="touched",
        robot=nominal,
        plant_model=true,
        friction=friction,
        contacts=tuple(forces),
        reference=_still(nv),
        dt=1e-3,
        duration=duration,
        transient=0.0,
        substeps=1,
        velocity_noise=1e-3,
        seed=seed,
    )
    run = simulate(scenario, compensate=False, observers=[], controller=hold)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", LogCleaningWarning)  # the repeats, dropped on purpose
        log = record(
            run,
            nominal,
            rate=RATE,
            jitter=5e-4,
            repeat_probability=REPEATS,
            encoder_resolution=1e-5,
            velocity_noise=1e-3,
            torque_offset=rng.uniform(-0.3, 0.3, nv),
            current_noise=0.02,
            current_resolution=0.01,
            seed=seed,
        ).cleaned()
    return TouchLog(log, tuple(touches), duration)


class Score(NamedTuple):
    """Detection against the truth: counts, rates, and the onset delays [s]."""

    touches: int
    found: int
    false_alarms: int
    beyond: int  # found touches isolated to a joint beyond the touched link
    minutes: float  # of detection time (after the quiet window)
    delays: tuple[float, ...]

    @property
    def rate(self) -> float:
        return self.found / self.touches

    @property
    def false_per_minute(self) -> float:
        return self.false_alarms / self.minutes


def score(events, touches, duration: float, quiet_end: float) -> Score:
    """Match each event to the first unmatched touch it starts within (−20 ms, end + 0.2 s)."""
    matched, false_alarms, beyond, delays = set(), 0, 0, []
    for event in events:
        hit = next(
            (
                i
                for i, touch in enumerate(touches)
                if i not in matched and touch.start - 0.02 <= event.start <= touch.end + 0.2
            ),
            None,
        )
        if hit is None:
            false_alarms += 1
            continue
        matched.add(hit)
        beyond += event.joint + 1 > touches[hit].link
        delays.append(event.start - touches[hit].start)
    minutes = (duration - quiet_end) / 60.0
    return Score(len(touches), len(matched), false_alarms, beyond, minutes, tuple(delays))
