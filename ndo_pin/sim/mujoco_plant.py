"""An optional second plant: the bundled arm's URDF loaded by MuJoCo, for exploratory runs.

``Scenario(plant="mujoco")`` runs the true robot in MuJoCo instead of RK4 on Pinocchio's
ABA. The unknowns keep their meaning: the link inertias (of ``plant_model`` if given, with
the payload merged in once it is attached) are written into MuJoCo's bodies, ``armature``
into ``dof_armature``; friction's viscous part is MuJoCo's joint damping, its Coulomb part
MuJoCo's ``frictionloss`` (ideal dry friction solved as a constraint, not the tanh or band
law), its offset an applied torque; ripples and contact wrenches (J(q)ᵀw) are applied
torques evaluated at the start of each control period and held over it.

It is a DIFFERENT INTEGRATOR: MuJoCo's ``implicitfast`` Euler with ``substeps`` steps per
period (damping implicit), first order in the step, against the default plant's
fourth-order RK4. Use it to look around quickly, and the default plant for numbers.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ndo_pin.errors import InvalidInputError, MissingDependencyError
from ndo_pin.models.loading import bundled_urdf_path
from ndo_pin.sim.contacts import TIME_TOLERANCE
from ndo_pin.sim.drive import contact_torque
from ndo_pin.sim.payload import with_payload

__all__ = ["MujocoPlant"]


def _set_inertias(mj_model, actual: pin.Model) -> None:
    import mujoco

    for joint in range(1, actual.njoints):
        body = mj_model.jnt_bodyid[mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_JOINT,
                                                      actual.names[joint])]  # fmt: skip
        inertia = actual.inertias[joint]
        moments, axes = np.linalg.eigh(inertia.inertia)
        if np.linalg.det(axes) < 0.0:
            axes[:, 0] = -axes[:, 0]
        quaternion = np.empty(4)
        mujoco.mju_mat2Quat(quaternion, axes.flatten())
        mj_model.body_mass[body] = inertia.mass
        mj_model.body_ipos[body] = inertia.lever
        mj_model.body_inertia[body] = moments
        mj_model.body_iquat[body] = quaternion


class MujocoPlant:
    """The true robot in MuJoCo, with the interface the engine needs (``engine.LoopPlant``).

    Args:
        scenario: the ``Scenario`` (its robot must be the bundled ``"arm3r"``).
        nominal: the nominal model (for f_dis and the contacts' Jacobians).

    Raises:
        MissingDependencyError: MuJoCo is not installed.
        InvalidInputError: another robot than the bundled arm.
    """

    def __init__(self, scenario, nominal: pin.Model) -> None:
        try:
            import mujoco
        except ImportError:
            raise MissingDependencyError(
                "plant='mujoco' needs MuJoCo: pip install mujoco"
            ) from None
        if scenario.robot != "arm3r":
            raise InvalidInputError(
                f"expected robot 'arm3r' for plant='mujoco' (it loads the bundled URDF), got"
                f" {scenario.robot!r}"
            )
        self._mujoco, self._nominal, self._scenario = mujoco, nominal, scenario
        self._data_pin = nominal.createData()
        actual = scenario.plant_model if scenario.plant_model is not None else nominal
        loaded = with_payload(actual, scenario.payload) if scenario.payload else actual
        self._models = []
        for truth in (actual, loaded):
            model = mujoco.MjModel.from_xml_path(str(bundled_urdf_path("arm3r")))
            model.opt.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
            model.opt.timestep = scenario.dt / scenario.substeps
            model.opt.gravity[:] = nominal.gravity.linear
            _set_inertias(model, truth)
            model.dof_armature[:] = truth.armature
            friction = scenario.friction
            if friction is not None:
                model.dof_damping[:] = friction.viscous
                model.dof_frictionloss[:] = friction.coulomb
            self._models.append((model, mujoco.MjData(model)))
        self._attach = scenario.payload.attach_time if scenario.payload else 0.0
        self._offset = np.zeros(nominal.nv) if friction is None else np.array(friction.offset)
        self._contact_ids = [nominal.getFrameId(c.frame) for c in scenario.contacts]
        self._wrenches = [np.array(c.wrench) for c in scenario.contacts]
        self._q, self._dq, self._t = pin.neutral(nominal), np.zeros(nominal.nv), 0.0

    @property
    def nominal(self) -> pin.Model:
        """The nominal model."""
        return self._nominal

    @property
    def state(self) -> tuple[np.ndarray, np.ndarray]:
        """(q, q̇) [rad, rad/s], new arrays after every step."""
        return self._q, self._dq

    @property
    def contacts(self) -> tuple:
        """The scenario's contact wrenches."""
        return self._scenario.contacts

    def reset(self, q, dq, t: float = 0.0) -> None:
        """Set the state: q (nq,) [rad], q̇ (nv,) [rad/s], t [s]."""
        self._q, self._dq, self._t = np.array(q, float), np.array(dq, float), float(t)

    def external_torque(self) -> np.ndarray:
        """Σ J_fᵀ w_f of the contacts active now [N·m], (nv,)."""
        contacts = self._scenario.contacts
        torque = contact_torque(
            self._nominal, self._data_pin, self._q, self._t, contacts, self._contact_ids,
            self._wrenches,
        )  # fmt: skip
        return np.zeros(self._nominal.nv) if torque is None else torque

    def advance(self, tau: np.ndarray, dt: float) -> np.ndarray:
        """Hold τ (plus ripple, offset and contacts at t) over dt; return q̈ at t [rad/s²]."""
        mujoco, q, dq, t = self._mujoco, self._q, self._dq, self._t
        model, data = self._models[1 if t + TIME_TOLERANCE >= self._attach else 0]
        applied = tau - self._offset
        for ripple in self._scenario.ripples:
            applied = applied + ripple.torque(q, t)
        if self._scenario.contacts:
            applied = applied + self.external_torque()
        data.qpos[:], data.qvel[:], data.qfrc_applied[:] = q, dq, applied
        mujoco.mj_forward(model, data)
        first = data.qacc.copy()
        for _ in range(round(dt / model.opt.timestep)):
            mujoco.mj_step(model, data)
        self._q, self._dq, self._t = data.qpos.copy(), data.qvel.copy(), t + dt
        return first
