"""A held arm pushed at known surface points: logs with an exact truth, for the wiring of
contact localization (``detect_contacts(localize=...)``, contacts.csv, the CLIs, pages).

The arm holds its pose exactly (q̇ = 0), so the joint torque it logs is τ = G(q) − J_p(q)ᵀ F
during a push (the push's torque is taken up by the controller) and G(q) otherwise; the
momentum residual then converges to J_pᵀ F with the observer's lag. Noise: Gaussian on τ.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pinocchio as pin

from ndo_pin.logs import JointLog


class Pushed(NamedTuple):
    """A push: [start, end) [s], the candidate index in the surfaces, the world point [m] and
    the world force [N]."""

    start: float
    end: float
    candidate: int
    link: str
    point: np.ndarray
    force: np.ndarray


def point_jacobian(model, data, q, joint: int, world: np.ndarray) -> np.ndarray:
    """The (3, nv) Jacobian of a point fixed to ``joint`` at ``world`` [m], world axes."""
    pin.computeJointJacobians(model, data, q)
    J = pin.getJointJacobian(model, data, joint, pin.LOCAL_WORLD_ALIGNED)
    offset = world - data.oMi[joint].translation
    return J[:3] - pin.skew(offset) @ J[3:]


def surface_push(
    model,
    surfaces,
    q,
    candidate: int,
    magnitude: float,
    start: float,
    end: float,
    tilt: float = 0.2,
) -> Pushed:
    """A push at ``candidate`` into the surface (inward normal, tilted by ``tilt`` rad)."""
    data = model.createData()
    pin.forwardKinematics(model, data, q)
    joint = int(surfaces.joint[candidate])
    pose = data.oMi[joint]
    world = pose.act(surfaces.point[candidate])
    inward = -(pose.rotation @ surfaces.normal[candidate])
    side = np.cross(inward, [0.0, 0.0, 1.0] if abs(inward[2]) < 0.9 else [1.0, 0.0, 0.0])
    side /= np.linalg.norm(side)
    direction = np.cos(tilt) * inward + np.sin(tilt) * side
    link = surfaces.links[int(surfaces.link[candidate])]
    return Pushed(start, end, candidate, link, world, magnitude * direction)


def held_log(
    model, q, pushes, *, duration: float, rate: float = 1000.0, noise: float = 0.01, seed: int = 0
) -> JointLog:
    """The log of the held arm (module docstring), ``rate`` [Hz] for ``duration`` [s]."""
    q = np.asarray(q, dtype=float)
    t = np.arange(int(duration * rate)) / rate
    data = model.createData()
    gravity = pin.computeGeneralizedGravity(model, data, q)
    tau = np.tile(gravity, (len(t), 1))
    for push in pushes:
        joint = _joint_of(model, push)
        J = point_jacobian(model, data, q, joint, push.point)
        inside = (t >= push.start) & (t < push.end)
        tau[inside] -= J.T @ push.force
    tau += np.random.default_rng(seed).normal(0.0, noise, tau.shape)
    zeros = np.zeros((len(t), model.nv))
    return JointLog(
        t=t, q=np.tile(q, (len(t), 1)), dq=zeros, tau=tau, joint_names=tuple(model.names[1:])
    )


def _joint_of(model, push) -> int:
    return int(model.frames[model.getFrameId(push.link, pin.FrameType.BODY)].parentJoint)
