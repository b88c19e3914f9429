"""The TRUE robot of a simulation: what the controller's nominal model does not know.

    M_a(q) q̈ + C_a(q, q̇) q̇ + G_a(q) = τ + Σ τ_ripple(q, t) − τ_friction(q̇) + Σ J_fᵀ(q) w_f(t)

where the subscript a marks the actual model: ``actual`` (a different robot, e.g. perturbed
inertias or motor ``armature``; the nominal one if omitted), carrying an unknown ``Payload``
from its ``attach_time`` on. τ is the motor torque, held constant over each control period
(zero-order hold); w_f are the ``ContactForce`` wrenches. Forward dynamics is Pinocchio's
ABA on the actual model (armature included), integrated by classical Runge–Kutta 4 with
``substeps`` equal sub-steps per control period.

API:
    ``Plant(nominal, actual=None, payload=None, friction=None, ripples=(), contacts=(),
    substeps=1)``
    ``reset(q, dq, t=0.0)``     set the state.
    ``step(tau, dt)``           integrate over [t, t + dt] with τ held (inputs checked).
    ``advance(tau, dt)``        the same without checks, returning the first RK4 stage's q̈
                                (the engine's inner loop).
    ``q``, ``dq``, ``t``        the state (copies) [rad], [rad/s], [s]; ``state`` without copies.
    ``acceleration(tau)``      the plant's q̈ at the current state under τ [rad/s²].
    ``disturbance(tau)``       f_dis of eq. (3) as the NOMINAL model sees it [N·m].
    ``external_torque()``      Σ J_fᵀ w_f of the active contacts at the current state [N·m].
    ``model``, ``nominal``     the actual model at the current time and the nominal one.

Cogging ripple reads q as joint angles, so it needs nq == nv (revolute/prismatic joints).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from functools import partial

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from ndo_pin.checks import finite_vector, integer
from ndo_pin.errors import InvalidInputError, ModelError
from ndo_pin.friction import JointFriction
from ndo_pin.sim.contacts import TIME_TOLERANCE, ContactForce
from ndo_pin.sim.drive import acceleration_function, contact_torque
from ndo_pin.sim.payload import Payload, with_payload
from ndo_pin.sim.ripple import CoggingRipple, SinusoidalRipple

__all__ = ["Plant"]


def _check_actual(nominal: pin.Model, actual: pin.Model) -> None:
    if (actual.nq, actual.nv) != (nominal.nq, nominal.nv):
        raise ModelError(
            f"expected a plant model with nq = {nominal.nq}, nv = {nominal.nv} like the nominal"
            f" one, got nq = {actual.nq}, nv = {actual.nv}"
        )


class Plant:
    """The simulated robot: actual model + payload + friction + ripple + contacts.

    Args:
        nominal: the nominal model the controller and observer use; it is not modified.
        actual: the true robot (same joints as ``nominal``), copied; ``None`` for a copy of
            the nominal model.
        payload: unknown payload added to a copy of the actual model from its
            ``attach_time`` on; ``None`` for none.
        friction: joint friction; ``None`` for a frictionless plant.
        ripples: torque ripples (``CoggingRipple`` / ``SinusoidalRipple``), summed.
        contacts: external wrenches (``ContactForce``), summed.
        substeps: RK4 sub-steps per ``step``, ≥ 1.
    """

    def __init__(
        self,
        nominal: pin.Model,
        actual: pin.Model | None = None,
        payload: Payload | None = None,
        friction: JointFriction | None = None,
        ripples: Sequence[CoggingRipple | SinusoidalRipple] = (),
        contacts: Sequence[ContactForce] = (),
        substeps: int = 1,
    ) -> None:
        nv = nominal.nv
        substeps = integer("substeps", substeps, 1)
        for part in ([friction] if friction is not None else []) + list(ripples):
            if part.nv != nv:
                raise InvalidInputError(
                    f"expected {type(part).__name__} for {nv} joints, got {part.nv}"
                )
        if any(isinstance(r, CoggingRipple) for r in ripples) and nominal.nq != nv:
            raise InvalidInputError(
                f"expected nq == nv for cogging ripple, got nq={nominal.nq}, nv={nv}"
            )
        for contact in contacts:
            if not nominal.existFrame(contact.frame):
                raise ModelError(f"expected a frame named {contact.frame!r} for the contact")
        if actual is not None:
            _check_actual(nominal, actual)
        self._nominal = nominal
        self._nominal_data = nominal.createData()
        bare = pin.Model(nominal if actual is None else actual)
        loaded = with_payload(bare, payload) if payload is not None else bare
        self._bare, self._bare_data = bare, bare.createData()
        self._loaded, self._loaded_data = loaded, loaded.createData()
        self._attach = 0.0 if payload is None else payload.attach_time
        self._payload, self._friction, self._ripples = payload, friction, tuple(ripples)
        self._contacts = tuple(contacts)
        self._contact_ids = tuple(bare.getFrameId(c.frame) for c in self._contacts)
        self._wrenches = tuple(np.array(c.wrench) for c in self._contacts)
        self._substeps = substeps
        self._euclidean = nominal.nq == nv
        self._step_dt, self._steps = math.nan, ()
        forces = (self._friction, self._ripples, self._contacts, self._contact_ids, self._wrenches)
        self._accel_bare = acceleration_function(bare, self._bare_data, *forces)
        self._accel_loaded = acceleration_function(loaded, self._loaded_data, *forces)
        self.reset(pin.neutral(nominal), np.zeros(nv))

    # -- state -------------------------------------------------------------------------
    def reset(self, q: ArrayLike, dq: ArrayLike, t: float = 0.0) -> None:
        """Set the state: configuration q (nq,) [rad], velocity dq (nv,) [rad/s], time t [s]."""
        self._q = finite_vector("q", q, self._nominal.nq)
        self._dq = finite_vector("dq", dq, self._nominal.nv)
        self._t = float(t)

    @property
    def q(self) -> np.ndarray:
        """Configuration [rad], (nq,) (a copy)."""
        return self._q.copy()

    @property
    def dq(self) -> np.ndarray:
        """Velocity [rad/s], (nv,) (a copy)."""
        return self._dq.copy()

    @property
    def state(self) -> tuple[np.ndarray, np.ndarray]:
        """(q, q̇) without copies: new arrays after every step, never to be modified."""
        return self._q, self._dq

    @property
    def t(self) -> float:
        """Time [s]."""
        return self._t

    @property
    def model(self) -> pin.Model:
        """The actual model at the current time (with the payload once it is attached)."""
        return self._dynamics(self._t)[0]

    @property
    def nominal(self) -> pin.Model:
        """The nominal model."""
        return self._nominal

    @property
    def payload(self) -> Payload | None:
        """The payload, if any."""
        return self._payload

    @property
    def friction(self) -> JointFriction | None:
        """The joint friction, if any."""
        return self._friction

    @property
    def ripples(self) -> tuple[CoggingRipple | SinusoidalRipple, ...]:
        """The torque ripples."""
        return self._ripples

    @property
    def contacts(self) -> tuple[ContactForce, ...]:
        """The contact wrenches."""
        return self._contacts

    # -- dynamics ----------------------------------------------------------------------
    def _dynamics(self, t: float) -> tuple[pin.Model, pin.Data]:
        if t + TIME_TOLERANCE >= self._attach:
            return self._loaded, self._loaded_data
        return self._bare, self._bare_data

    def _accel(self, t: float):
        return self._accel_loaded if t + TIME_TOLERANCE >= self._attach else self._accel_bare

    def acceleration(self, tau: ArrayLike) -> np.ndarray:
        """The plant's acceleration q̈ at the current state under motor torque τ [rad/s²], (nv,)."""
        tau = finite_vector("tau", tau, self._nominal.nv)
        return self._accel(self._t)(self._q, self._dq, self._t, tau).copy()

    def disturbance(self, tau: ArrayLike) -> np.ndarray:
        """f_dis of eq. (3) as the nominal model sees it at the current state [N·m], (nv,).

        f_dis = M(q) q̈ + C(q, q̇) q̇ + G(q) − τ with the nominal M, C, G and the plant's
        actual q̈ under τ: everything the nominal model does not explain (model error,
        payload, friction, ripple, contacts).
        """
        tau = finite_vector("tau", tau, self._nominal.nv)
        ddq = self._accel(self._t)(self._q, self._dq, self._t, tau)
        return pin.rnea(self._nominal, self._nominal_data, self._q, self._dq, ddq) - tau

    def external_torque(self) -> np.ndarray:
        """Σ J_fᵀ w_f of the contacts active now, at the current configuration [N·m], (nv,)."""
        model, data = self._dynamics(self._t)
        torque = contact_torque(
            model, data, self._q, self._t, self._contacts, self._contact_ids, self._wrenches
        )
        return np.zeros(self._nominal.nv) if torque is None else torque

    def step(self, tau: ArrayLike, dt: float) -> None:
        """Integrate over [t, t + dt] with τ held (zero-order hold), by RK4 sub-steps.

        Args:
            tau: motor torque [N·m], (nv,), constant over the interval.
            dt: interval length [s], > 0; split into ``substeps`` equal sub-steps.

        Raises:
            InvalidInputError: bad τ or dt, or the state became non-finite (unchanged then).
        """
        tau = finite_vector("tau", tau, self._nominal.nv)
        if not (math.isfinite(dt) and dt > 0.0):
            raise InvalidInputError(f"expected a finite dt > 0 [s], got {dt!r}")
        q, dq, t = self._q, self._dq, self._t
        self.advance(tau, dt)
        if not (np.all(np.isfinite(self._q)) and np.all(np.isfinite(self._dq))):
            bad_q, bad_dq = self._q, self._dq
            self._q, self._dq, self._t = q, dq, t
            raise InvalidInputError(
                f"the plant state became non-finite at t = {t + dt:.6g} s (q {bad_q.tolist()},"
                f" dq {bad_dq.tolist()}); the torque or the step is too large"
            )

    def advance(self, tau: np.ndarray, dt: float) -> np.ndarray:
        """``step`` without any checks: τ a float array (nv,), dt > 0 [s].

        Returns:
            q̈ of the first RK4 stage, at the state and time before the step [rad/s²], (nv,):
            the plant's acceleration just after t under τ (what ``disturbance`` needs).
        """
        q, dq, t = self._q, self._dq, self._t
        accel, h = self._accel(t), dt / self._substeps
        if dt != self._step_dt:
            # The step sizes as (nv,) arrays: array × array is the same IEEE product per
            # element as scalar × array, without converting the scalar on every call.
            self._step_dt = dt
            self._steps = tuple(np.full(len(dq), x) for x in (0.5 * h, h, h / 6.0))
        half, whole, sixth = self._steps
        # Positions move by q + v (np.add: the operator's ufunc, called directly), or by
        # pin.integrate where nq != nv.
        move = np.add if self._euclidean else partial(pin.integrate, self._dynamics(t)[0])
        t_half = 0.5 * h
        first = None
        for i in range(self._substeps):
            t0 = t + i * h
            a1 = accel(q, dq, t0, tau)
            if first is None:
                first = a1
            v2 = dq + half * a1
            a2 = accel(move(q, dq * half), v2, t0 + t_half, tau)
            v3 = dq + half * a2
            a3 = accel(move(q, v2 * half), v3, t0 + t_half, tau)
            v4 = dq + whole * a3
            a4 = accel(move(q, v3 * whole), v4, t0 + h, tau)
            # 2·x as x + x: the same number, an addition instead of a scalar product.
            q = move(q, (dq + (v2 + v2) + (v3 + v3) + v4) * sixth)
            dq = dq + sixth * (a1 + (a2 + a2) + (a3 + a3) + a4)
        self._q, self._dq, self._t = q, dq, t + dt
        return first
