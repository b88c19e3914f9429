"""A truth for contact localization: franky-sim's FR3 in MuJoCo pushed at points of its surface.

The arm is franky-sim's ``assets/fr3.xml`` made a 7-joint arm: its meshes found where they
are, the fingers welded to the hand (their joints, tendon, equality and actuator removed),
no actuators (torques are applied), no collisions, and no rotor inertia, joint damping or
dry friction: the recorded torque is what a link-side torque sensor measures, the torque that
reaches the links. Its bodies' masses and centres of mass can be perturbed (seeded) so that
the nominal URDF model is not the truth.

A joint impedance about q0 holds it: τ = g(q) + K (q0 − q) − D q̇ with g from the nominal
model (or tracks a reference, for free motion to identify the arm from). A push
(``SurfacePush``) is a force fixed in the frame of the joint that moves the point, applied at
that point with ``mj_applyFT``, ramped up and down (smoothstep), with the arm recorded at
1 kHz: q, q̇ (with encoder-like noise) and τ (with sensor noise).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from ndo_pin.errors import InvalidInputError, MissingDependencyError

__all__ = [
    "FR3_FINGERS",
    "PushRecording",
    "SurfacePush",
    "fr3_mujoco",
    "random_pushes",
    "record_pushes",
]

FR3_FINGERS = ("fr3_finger_joint1", "fr3_finger_joint2")
STIFFNESS = np.array([600.0, 600.0, 600.0, 600.0, 250.0, 150.0, 50.0])  # [N·m/rad]
DAMPING = 2.0 * np.sqrt(STIFFNESS * np.array([1.0, 1.0, 0.5, 0.5, 0.1, 0.05, 0.01]))


class SurfacePush:
    """One push: ``force`` (3,) [N] in joint ``joint``'s frame at ``point`` (3,) [m] in that
    frame, on URDF link ``link``; rises over ``rise`` [s] from ``start`` [s], holds for
    ``hold`` [s], falls over ``rise``."""

    def __init__(self, link, joint, point, force, start, rise=0.08, hold=0.3) -> None:
        self.link, self.joint = str(link), int(joint)
        self.point, self.force = np.array(point, float), np.array(force, float)
        self.start, self.rise, self.hold = float(start), float(rise), float(hold)

    @property
    def end(self) -> float:
        """When the force is back to zero [s]."""
        return self.start + 2.0 * self.rise + self.hold

    def scale(self, t: float) -> float:
        """The force's fraction at t: 0 → 1 (smoothstep), 1, 1 → 0."""
        x = min(t - self.start, self.end - t) / self.rise
        x = min(max(x, 0.0), 1.0)
        return x * x * (3.0 - 2.0 * x)


class PushRecording(NamedTuple):
    """t (N,) [s], q (N, 7) [rad], dq (N, 7) [rad/s], tau (N, 7) [N·m] (link side, noisy);
    point (P, 3) [m] and force (P, 3) [N] world of each push in the middle of its hold; the
    pushes."""

    t: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    tau: np.ndarray
    point: np.ndarray
    force: np.ndarray
    pushes: tuple[SurfacePush, ...]


def fr3_mujoco(perturb: float = 0.0, seed: int = 0):
    """franky-sim's FR3 as a 7-joint MuJoCo model (see the module's docstring).

    Args:
        perturb: bodies' masses × (1 + U(−perturb, perturb)) and centres of mass moved by
            U(−perturb, perturb) × 10 cm per axis (0: franky-sim's values).
        seed: the perturbation's seed.

    Raises:
        MissingDependencyError: MuJoCo or franky-sim is not installed.
    """
    try:
        import mujoco
    except ImportError:
        raise MissingDependencyError("the FR3 in MuJoCo needs mujoco: pip install mujoco") from None
    from ndo_pin.contact.source import franky_sim_fr3

    urdf = franky_sim_fr3()
    if urdf is None:
        raise MissingDependencyError("the FR3 in MuJoCo needs franky-sim: pip install franky-sim")
    root = ET.parse(Path(urdf).with_name("fr3.xml")).getroot()
    root.find("compiler").set("meshdir", str(Path(urdf).parent / "meshes"))
    for joint in root.iter("joint"):
        for name in ("damping", "armature", "frictionloss"):
            if name in joint.attrib:
                joint.set(name, "0")
    for tag in ("actuator", "tendon", "equality", "keyframe", "contact"):
        for element in root.findall(tag):
            root.remove(element)
    for body in root.iter("body"):
        for joint in body.findall("joint"):
            if joint.get("name", "").startswith("finger_joint"):
                body.remove(joint)
    model = mujoco.MjModel.from_xml_string(ET.tostring(root, encoding="unicode"))
    model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    model.opt.timestep = 0.001
    if perturb:
        rng = np.random.default_rng(seed)
        for body in range(1, model.nbody):
            model.body_mass[body] *= 1.0 + rng.uniform(-perturb, perturb)
            model.body_ipos[body] += rng.uniform(-perturb, perturb, 3) * 0.1
    return model


def random_pushes(surfaces, links, per_link, rng, *, start=0.5, gap=0.25, mu=0.5,
                  magnitude=(10.0, 25.0)) -> list[SurfacePush]:  # fmt: skip
    """``per_link`` pushes on each of ``links`` at random candidates of ``surfaces``, with a
    force of ``magnitude`` [N] inside the friction cone (coefficient μ·0.9) about the inward
    normal, one after the other from ``start`` [s] with ``gap`` [s] between them."""
    pushes, t = [], float(start)
    for name in links:
        rows = np.flatnonzero(surfaces.link == surfaces.links.index(name))
        for k in rng.choice(rows, per_link, replace=False):
            n = surfaces.normal[k]
            tangent = np.cross(n, rng.normal(size=3))
            tangent /= np.linalg.norm(tangent)
            direction = -n + 0.9 * mu * np.sqrt(rng.uniform()) * tangent
            force = rng.uniform(*magnitude) * direction / np.linalg.norm(direction)
            push = SurfacePush(name, surfaces.joint[k], surfaces.point[k], force, t)
            pushes.append(push)
            t = push.end + gap
    return pushes


def record_pushes(nominal: pin.Model, mj_model, q0, pushes, *, tau_noise=0.03,
                  q_noise=2e-5, dq_noise=2e-3, seed=0, tail=0.25, reference=None,
                  duration=None) -> PushRecording:  # fmt: skip
    """Hold the arm at q0 (or track ``reference``) and push it: a recording at the model's
    time step (1 ms).

    Args:
        nominal: the nominal model (the hold's gravity torque), nv = 7.
        mj_model: from ``fr3_mujoco``.
        q0: (7,) [rad] the held (and first) configuration.
        pushes: ``SurfacePush`` es (their joints are the nominal model's).
        tau_noise, q_noise, dq_noise: standard deviations of the recorded τ [N·m], q [rad],
            q̇ [rad/s] noise.
        seed: the noise's seed.
        tail: recorded time after the last push [s].
        reference: a ``MultiSineReference`` (anything with ``sample(t) -> (q_d, q̇_d, q̈_d)``)
            tracked by the impedance with the nominal model's RNEA as feedforward (free
            motion for an identification); None: hold q0.
        duration: the recording's length [s] (default: until ``tail`` after the last push).
    """
    import mujoco

    if nominal.nv != mj_model.nv:
        raise InvalidInputError(
            f"expected a nominal model with nv = {mj_model.nv}, got {nominal.nv}"
        )
    data = mujoco.MjData(mj_model)
    pin_data = nominal.createData()
    q0 = np.asarray(q0, dtype=float)
    data.qpos[:] = q0
    bodies = {}
    for push in pushes:
        name = nominal.names[push.joint]
        joint = mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_JOINT, name)
        bodies[push.joint] = int(mj_model.jnt_bodyid[joint])
    if duration is None:
        duration = (max(p.end for p in pushes) if pushes else 0.0) + tail
    steps = round(duration / mj_model.opt.timestep)
    rng = np.random.default_rng(seed)
    t = np.arange(steps) * mj_model.opt.timestep
    q, dq, tau = np.empty((steps, 7)), np.empty((steps, 7)), np.empty((steps, 7))
    mids = {id(p): p.start + p.rise + 0.5 * p.hold for p in pushes}
    point, force = np.zeros((len(pushes), 3)), np.zeros((len(pushes), 3))
    for i in range(steps):
        qi, vi = data.qpos.copy(), data.qvel.copy()
        mujoco.mj_kinematics(mj_model, data)  # the bodies' poses at qi (mj_step's are older)
        if reference is None:
            g = pin.computeGeneralizedGravity(nominal, pin_data, qi)
            command = g + STIFFNESS * (q0 - qi) - DAMPING * vi
        else:
            qd, vd, ad = reference.sample(t[i])
            feedforward = pin.rnea(nominal, pin_data, qi, vi, ad)
            command = feedforward + STIFFNESS * (qd - qi) + DAMPING * (vd - vi)
        data.qfrc_applied[:] = command
        for n, push in enumerate(pushes):
            s = push.scale(t[i])
            if s <= 0.0:
                continue
            body = bodies[push.joint]
            R = data.xmat[body].reshape(3, 3)
            at, f = data.xpos[body] + R @ push.point, s * (R @ push.force)
            mujoco.mj_applyFT(mj_model, data, f, np.zeros(3), at, body, data.qfrc_applied)
            if abs(t[i] - mids[id(push)]) < 0.5 * mj_model.opt.timestep:
                point[n], force[n] = at, f
        mujoco.mj_step(mj_model, data)
        q[i], dq[i], tau[i] = qi, vi, command
    q += rng.normal(scale=q_noise, size=q.shape)
    dq += rng.normal(scale=dq_noise, size=dq.shape)
    tau += rng.normal(scale=tau_noise, size=tau.shape)
    return PushRecording(t, q, dq, tau, point, force, tuple(pushes))
