"""The linear-in-parameters joint torque: τ = W(q, q̇, q̈) θ, one row block per sample.

Rigid bodies: Pinocchio's joint-torque regressor (``computeJointTorqueRegressor``) gives
RNEA(q, q̇, q̈) = Φ(q, q̇, q̈) θ_I with θ_I stacking, for every moving body i = 1..nb (the body
carried by joint i), ``Inertia.toDynamicParameters()``:

    [m, m c_x, m c_y, m c_z, I_xx, I_xy, I_yy, I_xz, I_yz, I_zz]      [kg, kg·m, kg·m²]

with c the centre of mass and I the rotational inertia about the JOINT frame's origin, in
joint-frame axes (I = I_c + m (cᵀc·1 − c cᵀ)). ``tests/test_identification_parts.py``
checks W θ == RNEA + friction to 1e-10.

Beyond the rigid bodies (``Terms``), per joint j, appended in this order:

    armature  r_j q̈_j                        rotor inertia [kg·m²]          (Pinocchio's
                                                                             model.armature)
    viscous   F_v,j q̇_j                      [N·m·s/rad]
    coulomb   F_c,j tanh(q̇_j / v_s)          [N·m], v_s the stated velocity scale [rad/s]
    offset    τ_0,j                           [N·m], a constant (sensor offset, gravity
                                              compensation spring, cable)

so that the motor torque is τ = W θ and friction resists the motion (the sign convention of
``ndo_pin.friction``). The Coulomb column is ``JointFriction.torque`` with unit levels, so the
identified friction evaluates exactly the law that was fitted (one definition of tanh(q̇/v_s)).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ndo_pin.checks import finite_number
from ndo_pin.errors import InvalidInputError
from ndo_pin.friction import JointFriction

__all__ = [
    "FRICTION_TERMS",
    "INERTIAL_NAMES",
    "Terms",
    "inertial_parameters",
    "parse_friction",
    "regressor",
]

INERTIAL_NAMES = ("m", "mcx", "mcy", "mcz", "Ixx", "Ixy", "Iyy", "Ixz", "Iyz", "Izz")
"""The ten dynamic parameters of one body, in ``Inertia.toDynamicParameters()`` order."""

FRICTION_TERMS = ("viscous", "coulomb", "offset")


def parse_friction(friction: str | None) -> tuple[str, ...]:
    """The friction terms named by ``friction``: "coulomb_viscous_offset", "viscous", None...

    Raises:
        InvalidInputError: an unknown or repeated term.
    """
    if friction is None or friction == "none":
        return ()
    if not isinstance(friction, str):
        raise InvalidInputError(
            f"expected friction as terms joined by '_' from {FRICTION_TERMS}, got {friction!r}"
        )
    words = friction.split("_")
    unknown = [w for w in words if w not in FRICTION_TERMS]
    if unknown or len(set(words)) != len(words):
        raise InvalidInputError(
            f"expected friction as distinct terms joined by '_' from {FRICTION_TERMS}"
            f" (e.g. 'coulomb_viscous_offset'), got {friction!r}"
        )
    return tuple(t for t in FRICTION_TERMS if t in words)


@dataclass(frozen=True)
class Terms:
    """Which columns the regressor has.

    Attributes:
        inertia: the 10 rigid-body parameters of every moving body.
        armature: one rotor inertia per joint.
        friction: friction terms per joint, a subset of ``FRICTION_TERMS`` in that order.
        velocity_scale: v_s of the smooth Coulomb term tanh(q̇/v_s) [rad/s], > 0.
    """

    inertia: bool = True
    armature: bool = True
    friction: tuple[str, ...] = FRICTION_TERMS
    velocity_scale: float = 0.01

    def __post_init__(self) -> None:
        if finite_number("velocity_scale", self.velocity_scale, "[rad/s]") <= 0.0:
            raise InvalidInputError(
                f"expected velocity_scale > 0 [rad/s], got {self.velocity_scale!r}"
            )

    def names(self, model: pin.Model) -> tuple[str, ...]:
        """Parameter names, e.g. ``panda_joint3.mcx``, ``armature.panda_joint3``, (p,)."""
        joints = list(model.names)[1:]
        names = [f"{j}.{p}" for j in joints for p in INERTIAL_NAMES] if self.inertia else []
        groups = (["armature"] if self.armature else []) + list(self.friction)
        return tuple(names + [f"{g}.{j}" for g in groups for j in joints])

    def size(self, model: pin.Model) -> int:
        """Number of parameters p."""
        groups = int(self.armature) + len(self.friction)
        return (10 * (model.njoints - 1) if self.inertia else 0) + groups * model.nv


def inertial_parameters(model: pin.Model) -> np.ndarray:
    """θ_I of ``model``: the 10 dynamic parameters of each moving body, (10·nb,)."""
    return np.concatenate(
        [model.inertias[i].toDynamicParameters() for i in range(1, model.njoints)]
    )


def _unit_coulomb(nv: int, velocity_scale: float) -> JointFriction:
    """The friction law whose torque is the Coulomb column: F_c = 1, F_v = τ_0 = 0."""
    return JointFriction((1.0,) * nv, (0.0,) * nv, velocity_scale=velocity_scale)


def regressor(
    model: pin.Model,
    data: pin.Data,
    terms: Terms,
    q: np.ndarray,
    dq: np.ndarray,
    ddq: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Stacked regressor W and the torque the terms NOT identified contribute.

    Args:
        model: the model (its kinematics; its inertias only matter when ``terms.inertia`` is
            False, its armature when ``terms.armature`` is False).
        data: a Data of ``model``.
        terms: the columns.
        q: configurations, (N, nq) [rad].
        dq: velocities, (N, nv) [rad/s].
        ddq: accelerations, (N, nv) [rad/s²].

    Returns:
        W, (N·nv, p), rows sample-major (row k·nv + j is joint j of sample k); and the known
        part τ_known, (N·nv,) [N·m]: RNEA with the model's inertias if they are not
        identified, plus the model's armature term if it is not, so τ = W θ + τ_known.
    """
    count, nv = len(q), model.nv
    nb = model.njoints - 1
    width = terms.size(model)
    W = np.zeros((count, nv, width))
    known = np.zeros((count, nv))
    if not terms.armature:
        known += np.asarray(model.armature) * ddq
    for k in range(count):
        if terms.inertia:
            W[k, :, : 10 * nb] = pin.computeJointTorqueRegressor(model, data, q[k], dq[k], ddq[k])
        else:  # RNEA includes the armature term: remove it, the branch above adds it back
            known[k] += pin.rnea(model, data, q[k], dq[k], ddq[k]) - model.armature * ddq[k]
    column = 10 * nb if terms.inertia else 0
    diagonal = np.arange(nv)
    blocks = [ddq] if terms.armature else []
    signals = {
        "viscous": dq,
        "coulomb": _unit_coulomb(nv, terms.velocity_scale).torque(dq),
        "offset": np.ones_like(dq),
    }
    blocks += [signals[t] for t in terms.friction]
    for block in blocks:
        W[:, diagonal, column + diagonal] = block
        column += nv
    return W.reshape(count * nv, width), known.reshape(-1)
