"""Seeded free-motion logs of the true Panda, made by inverse dynamics on a multi-sine.

Stand-in until the closed-loop engine simulates the Panda with a true plant: the joint
path is a sum of sines (exact q, q̇, q̈), the motor torque is the true robot's inverse
dynamics plus its friction and any external joint torque, and the log is degraded as a
driver would: velocity noise, torque noise, encoder quantisation.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

import ndo_pin

MID = np.array([0.0, -0.3, 0.0, -1.9, 0.0, 1.7, 0.8])


def multisine(t, seed, base=0.2, harmonics=5, amplitude=0.3):
    """q, q̇, q̈ of Σ_l (A/l) sin(2π l f0 t + φ_jl) around MID, (N, 7) each."""
    rng = np.random.default_rng(seed)
    phase = rng.uniform(0, 2 * np.pi, (harmonics, 7))
    gain = rng.uniform(0.5, 1.0, (harmonics, 7)) * amplitude
    q, dq, ddq = np.tile(MID, (len(t), 1)), np.zeros((len(t), 7)), np.zeros((len(t), 7))
    for h in range(1, harmonics + 1):
        w = 2 * np.pi * base * h
        arg = w * t[:, None] + phase[h - 1]
        a = gain[h - 1] / h
        q += a * np.sin(arg)
        dq += a * w * np.cos(arg)
        ddq -= a * w**2 * np.sin(arg)
    return q, dq, ddq


def record(
    true,
    friction,
    duration,
    seed,
    *,
    rate=1000.0,
    tau_ext=None,
    dq_noise=2e-3,
    tau_noise=0.05,
    quantum=1e-5,
    names=None,
):
    """A degraded log of the true robot on a multi-sine; tau_ext(t, q) (nv,) optional."""
    rng = np.random.default_rng(seed + 1000)
    t = np.arange(round(duration * rate)) / rate
    q, dq, ddq = multisine(t, seed)
    data = true.createData()
    tau = np.array([pin.rnea(true, data, q[k], dq[k], ddq[k]) for k in range(len(t))])
    tau += friction.torque(dq)
    f_ext = np.zeros_like(tau)
    if tau_ext is not None:
        f_ext = np.array([tau_ext(t[k], q[k]) for k in range(len(t))])
        tau -= f_ext
    return ndo_pin.JointLog.from_arrays(
        t,
        np.round(q / quantum) * quantum,
        tau + tau_noise * rng.standard_normal(tau.shape),
        dq=dq + dq_noise * rng.standard_normal(dq.shape),
        joint_names=list(true.names)[1:] if names is None else names,
        f_ext=f_ext,
    )


def observe(model, log, friction=None, gain=100.0):
    """``ndo_pin.estimate`` of a momentum observer told the friction, on a log."""
    return ndo_pin.estimate(ndo_pin.MomentumObserver(model, gain=gain, friction=friction), log)


def push(model, link, start, end, force=30.0, offset=(0.08, 0.08, 0.0)):
    """tau_ext(t, q): a push of ``force`` [N] on panda_link<link> during [start, end) at a
    point ``offset`` from the link frame, normal to joint <link>'s axis and its lever
    (so joint <link> feels it), J_pᵀ f [N·m]."""
    data = model.createData()
    frame = model.getFrameId(f"panda_link{link}")
    joint = model.frames[frame].parentJoint

    def tau_ext(t, q):
        if not (start <= t < end):
            return np.zeros(model.nv)
        pin.forwardKinematics(model, data, q)
        pin.updateFramePlacements(model, data)
        where = data.oMf[frame].act(np.array(offset))
        axis = data.oMi[joint].rotation[:, 2]
        lever = where - data.oMi[joint].translation
        direction = np.cross(axis, lever)
        force_vec = force * direction / np.linalg.norm(direction)
        jacobian = pin.computeFrameJacobian(model, data, q, frame, pin.LOCAL_WORLD_ALIGNED)
        # the wrench at the frame origin of a force applied at `where`
        torque = np.cross(where - data.oMf[frame].translation, force_vec)
        return jacobian.T @ np.concatenate([force_vec, torque])

    return tau_ext
