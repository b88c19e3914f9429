# ---
# jupyter:
#   jupytext:
#     formats: ipynb,py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
#       format_version: '1.3'
#       jupytext_version: 1.19.8
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # Making the residual mean something: identify, then weigh the payload and find the contacts
#
# On a real arm, an observer built on the vendor's URDF mostly estimates the URDF's errors:
# friction, rotor inertia, wrong masses. This notebook identifies a Panda from a recording
# of free motion, then uses the identified model to answer the two questions users ask of
# the residual: *what am I carrying?* and *did I touch something, where?*
#
# There is no real Panda here. The "true" robot below differs from the URDF by stated
# amounts (masses ±15 %, centres of mass ±2 cm, inertias ±20 %, a rotor inertia and
# Coulomb + viscous friction + an offset per joint); the closed-loop engine simulates it
# and the realistic recorder logs it as a 1 kHz driver would (velocity noise, encoder
# quantisation, torque from current with noise and a bias, repeated messages).

# %%
import dataclasses
import tempfile
import warnings
from pathlib import Path

import numpy as np
import pinocchio as pin
from IPython.display import Image, display

import ndo_pin
import ndo_pin.sim as sim
from ndo_pin.logs import LogCleaningWarning, read_log, record
from ndo_pin.residual import contact_thresholds
from ndo_pin.residual.figure import contacts_figure
from ndo_pin.sim.current_recording import record_currents

nominal = ndo_pin.load_model("panda_arm")  # the URDF, fingers locked: 7 joints
rng = np.random.default_rng(7)
true = pin.Model(nominal)
for i in range(1, true.njoints):
    body = nominal.inertias[i]
    true.inertias[i] = pin.Inertia(
        body.mass * (1 + rng.uniform(-0.15, 0.15)),
        body.lever + rng.uniform(-0.02, 0.02, 3),
        body.inertia * (1 + rng.uniform(-0.2, 0.2)),
    )
true.armature = rng.uniform(0.05, 0.3, 7)
friction = ndo_pin.JointFriction(
    rng.uniform(0.5, 2.0, 7),
    rng.uniform(0.2, 1.0, 7),
    rng.uniform(-0.3, 0.3, 7),
    velocity_scale=0.01,
)
bias = rng.uniform(-0.2, 0.2, 7)  # the torque sensors' offset [N·m]
# How the 1 kHz driver records every run below: velocity noise [rad/s], encoder quantum
# [rad], torque sensors' offset and current noise [N·m].
driver = dict(velocity_noise=2e-3, encoder_resolution=1e-5, torque_offset=bias, current_noise=0.05)

# %% [markdown]
# ## A free-motion recording
#
# Identification needs motion that excites the parameters: five sines per joint (0.2 to
# 1 Hz) around a mid pose, tracked by computed torque on the URDF. The URDF's last joint is
# about 40× lighter (M_jj at the mid pose) than the true one with its rotors, so the gains
# are scaled per joint by (M_jj + 0.3)/M_jj to keep the wrist from sticking in its friction.

# %%
mid = np.array([0.0, -0.3, 0.0, -1.9, 0.0, 1.7, 0.8])
harmonics = np.arange(1, 6)
M = np.diag(pin.crba(nominal, nominal.createData(), mid))
lighter = np.diag(pin.crba(true, true.createData(), mid)) / M
assert 35 < lighter.max() < 50 and lighter.argmax() == 6  # "about 40×", the last joint
scale = (M + 0.3) / M
logs = {}
for name, seed, duration in (("fit", 1, 20.0), ("held_out", 2, 10.0)):
    phases = np.random.default_rng(seed).uniform(0, 2 * np.pi, (7, 5))
    reference = sim.MultiSineReference(
        offset=tuple(mid),
        amplitude=tuple(map(tuple, np.tile(0.25 / harmonics, (7, 1)))),
        frequency=tuple(map(tuple, np.tile(0.2 * harmonics, (7, 1)))),
        phase=tuple(map(tuple, phases)),
    )
    free = sim.Scenario(
        name=name,
        robot=nominal,
        plant_model=true,
        friction=friction,
        reference=reference,
        kp=tuple(400 * scale),
        kd=tuple(40 * scale),
        dt=1e-3,
        duration=duration,
        transient=0.0,
        velocity_noise=2e-3,
        seed=seed,
    )
    run = sim.simulate(free, compensate=False, observers=[])
    logs[name] = record(run, nominal, **driver, repeat_probability=0.002, seed=seed).cleaned()
print({name: f"{len(log)} samples, {log.duration:.1f} s" for name, log in logs.items()})

# %% [markdown]
# ## Identification
#
# `identify` builds Pinocchio's joint-torque regressor for every sample, adds a column per
# joint for the rotor inertia (q̈), viscous (q̇), smooth Coulomb (tanh(q̇/0.01)) and offset
# terms, filters both sides with the same zero-phase 10 Hz low-pass, and solves one
# semidefinite program: least squares on the torques, every body's pseudo-inertia positive
# (physically realisable, Wensing et al. 2017), a light pull toward the URDF where the data
# cannot tell.

# %%
found = ndo_pin.identify(nominal, logs["fit"], validate=[logs["held_out"]], velocity_scale=0.01)
report = found.report
coulomb_error = np.array(found.friction.coulomb) / friction.coulomb - 1
viscous_error = np.array(found.friction.viscous) / friction.viscous - 1
reduction = np.array(report.rms_validate_nominal) / np.array(report.rms_validate)
print("held-out RMS torque error [N·m], URDF      :", np.round(report.rms_validate_nominal, 3))
print("held-out RMS torque error [N·m], identified:", np.round(report.rms_validate, 3))
print("reduction:", np.round(reduction, 1))
print("Coulomb error [%]:", np.round(100 * coulomb_error, 2))
print("viscous error [%]:", np.round(100 * viscous_error, 2))

# %%
assert np.abs(coulomb_error).max() < 0.05 and np.abs(viscous_error).max() < 0.05
assert reduction.min() > 5

# %% [markdown]
# ## What the data could not tell
#
# Of the 98 parameters, only the *base* parameters move the joint torques independently;
# the rest enter in combinations (the first body turns about a vertical axis: only its
# I_zz, together with the first rotor's inertia, shows). Those are listed as unexcited and
# stay near the URDF. They do not matter for the torques of any motion — but a single
# body's identified mass is not a measurement of that body's mass.

# %%
print(
    f"{report.rank} base parameters of {report.parameters},"
    f" condition number {report.condition_number:.0f}"
)
print(f"{len(report.unexcited)} not fixed by the data, e.g.:", ", ".join(report.unexcited[:8]))
error_armature = np.array(found.model.armature) - true.armature
print("armature error [kg·m²]:", np.round(error_armature, 3), "(joint 1: with body 1's I_zz)")
assert report.parameters == 98  # "of the 98 parameters": 10 per body + 4 per joint
assert "panda_joint1.m" in report.unexcited and report.rank < report.parameters

# %% [markdown]
# ## What am I carrying?
#
# The arm picks up a 2 kg box (a 10 cm cube, its centre 6 cm beyond the tool point) at
# t = 2 s. The momentum observer on the identified model, told the identified friction,
# sees only the load; `estimate_payload` fits its mass and centre of mass to the residual
# by least squares on the tool frame's body regressor.

# %%
box = sim.Payload(
    2.0, "panda_hand_tcp", (0.02, -0.01, 0.06), (2.0 * 0.1**2 / 6,) * 3, attach_time=2.0
)
# the held-out motion again, carrying the box, for 12 s
scenario = dataclasses.replace(free, name="payload", payload=box, duration=12.0, seed=3)
run = sim.simulate(scenario, compensate=False, observers=[])
loaded = record(run, nominal, **driver, seed=3)
observer = ndo_pin.MomentumObserver(found.model, gain=100.0, friction=found.friction)
estimate = ndo_pin.estimate(observer, loaded)
payload = ndo_pin.estimate_payload(
    found.model, loaded, estimate, "panda_hand_tcp", start=2.5, delay=1 / 100.0
)
com_error = np.linalg.norm(payload.com - box.com)
print(
    f"mass {payload.mass:.3f} ± {payload.mass_std:.3f} kg (true 2.000),"
    f" COM {np.round(100 * payload.com, 2)} cm (true {100 * np.array(box.com)} cm)"
)
assert abs(payload.mass / 2.0 - 1) < 0.03 and com_error < 0.01

# %% [markdown]
# The same question asked of the URDF (no identification) gives the friction and the
# model's errors as part of the load:

# %%
raw = ndo_pin.estimate(ndo_pin.MomentumObserver(nominal, gain=100.0), loaded)
with_urdf = ndo_pin.estimate_payload(
    nominal, loaded, raw, "panda_hand_tcp", start=2.5, delay=1 / 100.0
)
print(f"URDF: mass {with_urdf.mass:.2f} kg, COM {np.round(100 * with_urdf.com, 1)} cm")

# %% [markdown]
# ## Did I touch something, where?
#
# Pushes of 60 N on link 3 and then on link 6, 8 cm off their joint axes. The residual,
# through a one-sample first-order filter, is tared by its mean over 3 quiet seconds, and
# each joint's threshold is 6× its standard deviation there about its trend line (at least
# 0.4 N·m); an event lasts while some joint stays above half its
# threshold, or until the residual settles on a new level. The most distal joint that saw
# the push bounds where it was: on that joint's link or beyond.

# %%
contacts = []
for link, start in ((3, 4.0), (6, 7.0)):
    name = f"push_link{link}"
    parent = nominal.getFrameId(f"panda_link{link}")
    frame = nominal.frames[parent]
    placement = frame.placement * pin.SE3(np.eye(3), np.array([0.08, 0.08, 0.0]))
    nominal.addFrame(pin.Frame(name, frame.parentJoint, parent, placement, pin.FrameType.OP_FRAME))
    data = nominal.createData()
    q_start = reference.sample(start)[0]
    pin.framesForwardKinematics(nominal, data, q_start)
    joint = data.oMi[frame.parentJoint]
    direction = np.cross(joint.rotation[:, 2], data.oMf[-1].translation - joint.translation)
    force = 60.0 * direction / np.linalg.norm(direction)
    contacts.append(sim.ContactForce(name, (*force, 0, 0, 0), start, start + 0.3))
true_pushed = pin.Model(nominal)
for i in range(1, true.njoints):
    true_pushed.inertias[i] = true.inertias[i]
true_pushed.armature = true.armature
scenario = dataclasses.replace(
    free, name="pushes", plant_model=true_pushed, contacts=tuple(contacts), duration=9.0, seed=4
)
run = sim.simulate(scenario, compensate=False, observers=[])
pushed = record(run, nominal, **driver, seed=4)
estimate = ndo_pin.estimate(observer, pushed)
events = ndo_pin.detect_contacts(estimate, quiet=(0.5, 3.5))
for event in events:
    print(f"{event.start:.3f}–{event.end:.3f} s: on the link of {event.joint_name} or beyond")
thresholds = contact_thresholds(estimate, (0.5, 3.5))
png = Path(tempfile.mkdtemp(prefix="ndo_contacts_")) / "contacts.png"
contacts_figure(estimate, events, thresholds).savefig(png, dpi=80)
display(Image(filename=str(png)))
assert [e.joint_name for e in events] == ["panda_joint3", "panda_joint6"]
assert all(0 <= e.start - c.start <= 0.02 for e, c in zip(events, contacts, strict=True))

# %% [markdown]
# What it could not tell: a force's line through a joint's axis leaves that joint silent,
# so isolation gives a bound ("this link or beyond"), not the link itself; and the wrench
# at a frame is only as observable as the Jacobian's rank there (`estimate_wrench` says
# which directions the joints cannot see).

# %% [markdown]
# ## An arm that measures current: calibrating its drive gains
#
# A UR (or an xArm) logs motor currents, not torques: τ = k ∘ (i − i₀), with k the torque
# constant through the gear, which the maker states nominally and which differs per arm
# and joint (docs/current.md). Below, a UR5 whose bodies differ from the URDF as the Panda's
# did, with rotor inertia and friction, and whose drives are 6–18 % stronger than nominal
# on five joints and 12 % weaker on the last. Its runs are written as the CSV that ur_rtde's
# `startFileRecording` writes (500 Hz, `actual_q_*`, `actual_qd_*`, `actual_current_*`,
# `target_moment_*`, …) and read back as they are.

# %%
ur5 = ndo_pin.load_model("ur5")
rng = np.random.default_rng(7)
true_ur5 = pin.Model(ur5)
for i in range(1, true_ur5.njoints):
    body = ur5.inertias[i]
    true_ur5.inertias[i] = pin.Inertia(
        body.mass * (1 + rng.uniform(-0.15, 0.15)),
        body.lever + rng.uniform(-0.02, 0.02, 3),
        body.inertia * (1 + rng.uniform(-0.2, 0.2)),
    )
true_ur5.armature = rng.uniform(0.05, 0.3, 6)
ur5_friction = ndo_pin.JointFriction(
    rng.uniform(1.0, 4.0, 6),
    rng.uniform(0.5, 2.0, 6),
    rng.uniform(-0.5, 0.5, 6),
    velocity_scale=0.05,
)
k_nominal = np.array([10.0, 10.0, 8.0, 4.0, 4.0, 4.0])  # [N·m/A], the maker's
k_true = k_nominal * (1 + np.array([0.08, 0.14, 0.11, 0.18, 0.06, -0.12]))
folder = Path(tempfile.mkdtemp(prefix="ndo_ur5_"))
harmonics = np.arange(1, 5)
ur_mid = np.array([0.0, -1.4, 1.4, -1.6, -1.57, 0.0])
M = np.diag(pin.crba(ur5, ur5.createData(), ur_mid))
runs = {}
# name: (seed, trajectory, load [kg] and COM [m] at tool0, or None)
plan = {
    "a_unloaded": (41, 1, None),
    "a_loaded": (42, 1, (2.8, (0.01, -0.02, 0.06))),
    "b_unloaded": (43, 2, None),
    "b_heavy": (45, 2, (4.0, (-0.02, 0.01, 0.08))),
}
for name, (seed, trajectory, load) in plan.items():
    calibration = trajectory == 1  # A: 20 s, wide wrist motion, wrist_2's axis tilted
    spans = (0.6, 0.35, 0.4, 1.2, 1.2, 1.2) if calibration else (0.6, 0.35, 0.4, 0.8, 0.8, 0.8)
    center = ur_mid + np.array([0, 0, 0, 0.7, 0, 0]) if calibration else ur_mid
    draw = np.random.default_rng(trajectory)
    amplitude = np.outer(spans, 1.0 / harmonics) * draw.uniform(0.6, 1.0, (6, 4)) / 1.6
    frequency = np.tile(0.2 * harmonics, (6, 1))
    reference = sim.MultiSineReference(
        tuple(center),
        tuple(map(tuple, amplitude)),
        tuple(map(tuple, frequency)),
        tuple(map(tuple, draw.uniform(0, 2 * np.pi, (6, 4)))),
    )
    payload = None
    if load is not None:
        payload = sim.Payload(load[0], "tool0", load[1], (load[0] * 0.08**2 / 6,) * 3)
    scenario = sim.Scenario(
        robot=ur5, plant_model=true_ur5, friction=ur5_friction, payload=payload,
        reference=reference, kp=tuple(400 * (M + 0.3) / M), kd=tuple(40 * (M + 0.3) / M),
        dt=2e-3, duration=20.0 if calibration else 10.0, transient=0.0,
        velocity_noise=5e-4, seed=seed,
    )  # fmt: skip
    run = sim.simulate(scenario, compensate=False, observers=[])
    record_currents(
        run, ur5, folder / f"{name}.csv", torque_constant=k_true, nominal_constant=k_nominal,
        current_offset=(0.03, -0.05, 0.02, 0.01, -0.02, 0.015), current_noise=0.01,
        current_resolution=2e-3, rate=500.0, repeat_probability=0.01, encoder_resolution=1e-5,
        velocity_noise=3e-3, start=1000.0 + 37.0 * seed, seed=seed,
    )  # fmt: skip
    with warnings.catch_warnings():  # the repeated messages: counted in .cleaning
        warnings.simplefilter("ignore", LogCleaningWarning)
        runs[name] = read_log(folder / f"{name}.csv")
print(runs["a_loaded"].cleaning.summary())
print((folder / "a_loaded.csv").read_text().splitlines()[0][:160], "…")
print(runs["a_loaded"].joint_names, runs["a_loaded"].tau is None)

# %% [markdown]
# With the maker's gains, the held-out 4 kg load (trajectory B, the unloaded run of B as the
# baseline) comes out light by about as much as the drives are strong:

# %%
nominal_gains = ndo_pin.DriveGains.from_nominal(runs["a_loaded"].joint_names, k_nominal)


def weigh(gains):
    """The held-out 4 kg load with these gains, the unloaded run of B as the baseline."""
    loaded, unloaded = (runs[n].with_drive_gains(gains) for n in ("b_heavy", "b_unloaded"))
    f_loaded, f_unloaded = (
        ndo_pin.estimate(ndo_pin.MomentumObserver(ur5, gain=20.0), log)
        for log in (loaded, unloaded)
    )
    return ndo_pin.estimate_payload(ur5, loaded, f_loaded, "tool0", baseline=(unloaded, f_unloaded))


light = weigh(nominal_gains)
print(f"nominal gains: {light.mass:.3f} kg for 4 kg ({100 * (light.mass / 4 - 1):+.1f} %)")
assert -0.13 < light.mass / 4 - 1 < -0.09  # "about −11 %"

# %% [markdown]
# `calibrate_drive_gains` compares the loaded and the unloaded run of trajectory A (aligned
# in time: they were recorded 37 s apart on the controller's clock): the difference of the
# currents is the 2.8 kg load's torque divided by k, the known mass fixes the scale, and the
# load's COM (and inertia) are estimated with the gains. Joints the load does not torque
# enough keep the nominal gain, and the result says which.

# %%
gains = ndo_pin.calibrate_drive_gains(
    ur5, runs["a_unloaded"], runs["a_loaded"], mass=2.8, frame="tool0", nominal=nominal_gains
)
error = gains.k / k_true - 1
calibrated = np.array(gains.calibrated)
print("k error [%]   :", np.round(100 * error, 2))
print("stated σ [%]  :", np.round(100 * gains.k_std / gains.k, 2))
print("kept nominal  :", gains.nominal_joints)
print("load COM [cm] :", np.round(100 * gains.load_com, 2), "(true 1, −2, 6)")
heavy = weigh(gains)
com_cm = np.round(100 * heavy.com, 2)
print(f"calibrated: {heavy.mass:.4f} ± {heavy.mass_std:.4f} kg for 4 kg, COM {com_cm} cm")
assert np.all(np.abs(error[calibrated]) < 0.01) and calibrated[1:4].all()
assert abs(heavy.mass / 4 - 1) < 0.02 and np.linalg.norm(heavy.com - (-0.02, 0.01, 0.08)) < 0.01

# %% [markdown]
# The same from the command line, on the files as written: `python -m ndo_pin calibrate
# a_unloaded.csv a_loaded.csv --robot ur5 --mass 2.8 --frame tool0 --nominal-k 10 10 8 4 4 4
# --out gains.json`, then `estimate b_heavy.csv --robot ur5 --drive-gains gains.json
# --payload-frame tool0 --payload-baseline b_unloaded.csv` (docs/current.md).
