"""Test robots: the fingerless Panda, and a "true" Panda that differs from it by stated amounts.

The true robot (seeded) differs from the nominal URDF per body by: mass × (1 + δ_m),
δ_m ~ U(−15 %, +15 %); centre of mass moved by U(−2, 2) cm per axis; rotational inertia
about the centre of mass × (1 + δ_I), δ_I ~ U(−20 %, +20 %); per joint a rotor inertia
(armature) U(0.05, 0.3) kg·m², Coulomb friction U(0.5, 2) N·m with v_s = 0.01 rad/s, viscous
U(0.2, 1) N·m·s/rad and an offset U(−0.3, 0.3) N·m.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import pinocchio as pin

import ndo_pin
from ndo_pin.friction import JointFriction

VELOCITY_SCALE = 0.01


PUSH_OFFSET = (0.08, 0.08, 0.0)  # [m] in each link's frame: off the joint axis


@lru_cache(maxsize=1)
def panda() -> pin.Model:
    """The Panda with its fingers locked, nv = 7, with a frame ``push_link<i>`` on each link
    (PUSH_OFFSET in panda_link<i>'s frame) where the tests push."""
    model = pin.Model(ndo_pin.load_model("panda_arm"))
    for link in range(1, 8):
        parent = model.getFrameId(f"panda_link{link}")
        frame = model.frames[parent]
        placement = frame.placement * pin.SE3(np.eye(3), np.array(PUSH_OFFSET))
        model.addFrame(
            pin.Frame(
                f"push_link{link}", frame.parentJoint, parent, placement, pin.FrameType.OP_FRAME
            )
        )
    return model


def perturbed_inertias(nominal: pin.Model, rng: np.random.Generator) -> pin.Model:
    """A copy of ``nominal`` whose bodies are off by stated amounts: mass ±15 %, centre of
    mass ±2 cm per axis, rotational inertia ±20 % (drawn body by body, in that order)."""
    true = pin.Model(nominal)
    for i in range(1, true.njoints):
        body = nominal.inertias[i]
        mass = body.mass * (1.0 + rng.uniform(-0.15, 0.15))
        com = body.lever + rng.uniform(-0.02, 0.02, 3)
        rotational = body.inertia * (1.0 + rng.uniform(-0.2, 0.2))
        true.inertias[i] = pin.Inertia(mass, com, rotational)
    return true


def true_panda(seed: int = 7) -> tuple[pin.Model, JointFriction]:
    """The "true" robot and its friction (module docstring)."""
    rng = np.random.default_rng(seed)
    true = perturbed_inertias(panda(), rng)
    nv = true.nv
    true.armature = rng.uniform(0.05, 0.3, nv)
    friction = JointFriction(
        coulomb=rng.uniform(0.5, 2.0, nv),
        viscous=rng.uniform(0.2, 1.0, nv),
        offset=rng.uniform(-0.3, 0.3, nv),
        velocity_scale=VELOCITY_SCALE,
    )
    return true, friction
