"""The "actual" robot of a simulation: the nominal model plus what the controller does not know.

    M_a(q) q̈ + C_a(q, q̇) q̇ + G_a(q) = τ + Σ τ_ripple(q, t) − τ_friction(q̇) + J_fᵀ(q) w(t)

where the subscript a marks the actual model (the nominal one carrying an unknown
``Payload``), τ is the motor torque, held constant over each control period (zero-order
hold), and w(t) an optional external wrench at a frame. Forward dynamics is Pinocchio's ABA
on the actual model, integrated by classical Runge–Kutta 4 with equal sub-steps no longer
than ``max_substep`` inside each control period.

API:
    ``Plant(nominal, payload=None, friction=None, ripples=(), wrench=None, wrench_frame="tip",
    max_substep=1e-3)``
    ``reset(q, dq, t=0.0)``              set the state.
    ``step(tau, dt)``                    integrate over [t, t + dt] with τ held.
    ``q``, ``dq``, ``t``                 the state (copies) [rad], [rad/s], [s].
    ``acceleration(tau)``               the plant's q̈ at the current state under τ [rad/s²].
    ``disturbance(tau)``                f_dis of eq. (3) as the NOMINAL model sees it,
                                        M q̈ + C q̇ + G − τ with the plant's actual q̈ [N·m].
    ``external_torque(t)``              J_fᵀ w(t) at the current configuration [N·m].
    ``model``, ``nominal``              the actual model (a copy) and the nominal one.

The external wrench is a callable ``t -> (6,)`` giving [f_x, f_y, f_z, n_x, n_y, n_z]
[N, N·m] in WORLD-ALIGNED axes applied at the frame's origin (Pinocchio's
LOCAL_WORLD_ALIGNED convention): its joint torque is J_fᵀ w with J_f the frame Jacobian in
that convention. ABA takes external forces per joint in the joint's LOCAL frame, so the
wrench is moved to the world origin (n + p_f × f) and then into the parent joint's frame.

Cogging ripple reads q as joint angles, so it needs nq == nv (revolute/prismatic joints).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from ndo_pin.checks import finite_vector
from ndo_pin.errors import InvalidInputError, ModelError
from ndo_pin.friction import JointFriction
from ndo_pin.sim.payload import Payload, with_payload
from ndo_pin.sim.ripple import CoggingRipple, SinusoidalRipple

__all__ = ["Plant", "Wrench"]

Wrench = Callable[[float], ArrayLike]


class Plant:
    """The simulated robot: nominal model + payload + friction + ripple + external wrench.

    Args:
        nominal: the nominal model the controller and observer use; it is not modified.
        payload: unknown payload added to a copy of the model; ``None`` for none.
        friction: joint friction; ``None`` for a frictionless plant.
        ripples: torque ripples (``CoggingRipple`` / ``SinusoidalRipple``), summed.
        wrench: optional external wrench, ``t -> (6,)`` [N, N·m], world-aligned axes at the
            origin of ``wrench_frame``.
        wrench_frame: frame the wrench acts at.
        max_substep: longest integration sub-step [s], > 0.
    """

    def __init__(
        self,
        nominal: pin.Model,
        payload: Payload | None = None,
        friction: JointFriction | None = None,
        ripples: Sequence[CoggingRipple | SinusoidalRipple] = (),
        wrench: Wrench | None = None,
        wrench_frame: str = "tip",
        max_substep: float = 1e-3,
    ) -> None:
        nv = nominal.nv
        if not (math.isfinite(max_substep) and max_substep > 0.0):
            raise InvalidInputError(f"expected max_substep > 0 [s], got {max_substep!r}")
        for part in ([friction] if friction is not None else []) + list(ripples):
            if part.nv != nv:
                raise InvalidInputError(
                    f"expected {type(part).__name__} for {nv} joints, got {part.nv}"
                )
        if any(isinstance(r, CoggingRipple) for r in ripples) and nominal.nq != nv:
            raise InvalidInputError(
                f"expected nq == nv for cogging ripple, got nq={nominal.nq}, nv={nv}"
            )
        if wrench is not None and not nominal.existFrame(wrench_frame):
            raise ModelError(f"expected a frame named {wrench_frame!r} for the wrench")
        self._nominal = nominal
        self._nominal_data = nominal.createData()
        self._model = with_payload(nominal, payload) if payload is not None else pin.Model(nominal)
        self._data = self._model.createData()
        self._payload, self._friction, self._ripples = payload, friction, tuple(ripples)
        self._wrench = wrench
        self._wrench_frame = wrench_frame
        if wrench is not None:
            self._frame_id = self._model.getFrameId(wrench_frame)
            self._wrench_joint = self._model.frames[self._frame_id].parentJoint
            self._fext = [pin.Force.Zero() for _ in range(self._model.njoints)]
        self._max_substep = float(max_substep)
        self._euclidean = nominal.nq == nv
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
    def t(self) -> float:
        """Time [s]."""
        return self._t

    @property
    def model(self) -> pin.Model:
        """The actual model (nominal copy plus payload)."""
        return self._model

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

    # -- dynamics ----------------------------------------------------------------------
    def _wrench_forces(self, q: np.ndarray, t: float) -> list[pin.Force]:
        model, data = self._model, self._data
        wrench = np.asarray(self._wrench(t), dtype=float)
        if wrench.shape != (6,):
            raise InvalidInputError(
                f"expected the wrench callable to return (6,), got {wrench.shape}"
            )
        pin.forwardKinematics(model, data, q)
        origin = pin.updateFramePlacement(model, data, self._frame_id).translation
        # Move the wrench from the frame origin to the world origin, then into the joint frame.
        at_world = pin.Force(wrench[:3], wrench[3:] + np.cross(origin, wrench[:3]))
        self._fext[self._wrench_joint] = data.oMi[self._wrench_joint].actInv(at_world)
        return self._fext

    def _drive(self, q: np.ndarray, dq: np.ndarray, t: float, tau: np.ndarray) -> np.ndarray:
        """τ + ripple − friction [N·m], (nv,)."""
        for ripple in self._ripples:
            tau = tau + ripple.torque(q, t)
        if self._friction is not None:
            tau = tau - self._friction.torque(dq)
        return tau

    def _accel(self, q: np.ndarray, dq: np.ndarray, t: float, tau: np.ndarray) -> np.ndarray:
        drive = self._drive(q, dq, t, tau)
        if self._wrench is None:
            return pin.aba(self._model, self._data, q, dq, drive)
        return pin.aba(self._model, self._data, q, dq, drive, self._wrench_forces(q, t))

    def _advance(self, q: np.ndarray, v: np.ndarray, h: float) -> np.ndarray:
        return q + v * h if self._euclidean else pin.integrate(self._model, q, v * h)

    def acceleration(self, tau: ArrayLike) -> np.ndarray:
        """The plant's acceleration q̈ at the current state under motor torque τ [rad/s²], (nv,)."""
        tau = finite_vector("tau", tau, self._nominal.nv)
        return self._accel(self._q, self._dq, self._t, tau).copy()

    def disturbance(self, tau: ArrayLike) -> np.ndarray:
        """f_dis of eq. (3) as the nominal model sees it at the current state [N·m], (nv,).

        f_dis = M(q) q̈ + C(q, q̇) q̇ + G(q) − τ with the nominal M, C, G and the plant's
        actual q̈ under τ: everything the nominal model does not explain (payload, friction,
        ripple, external wrench).
        """
        tau = finite_vector("tau", tau, self._nominal.nv)
        ddq = self._accel(self._q, self._dq, self._t, tau)
        return pin.rnea(self._nominal, self._nominal_data, self._q, self._dq, ddq) - tau

    def external_torque(self, t: float | None = None) -> np.ndarray:
        """J_fᵀ w(t) at the current configuration [N·m], (nv,); zeros without a wrench."""
        if self._wrench is None:
            return np.zeros(self._nominal.nv)
        t = self._t if t is None else float(t)
        model, data = self._model, self._data
        jacobian = pin.computeFrameJacobian(
            model, data, self._q, self._frame_id, pin.LOCAL_WORLD_ALIGNED
        )
        return jacobian.T @ np.asarray(self._wrench(t), dtype=float)

    def step(self, tau: ArrayLike, dt: float) -> None:
        """Integrate over [t, t + dt] with τ held (zero-order hold), by RK4 sub-steps.

        Args:
            tau: motor torque [N·m], (nv,), constant over the interval.
            dt: interval length [s], > 0; split into ceil(dt / max_substep) equal sub-steps.
        """
        tau = finite_vector("tau", tau, self._nominal.nv)
        if not (math.isfinite(dt) and dt > 0.0):
            raise InvalidInputError(f"expected a finite dt > 0 [s], got {dt!r}")
        count = max(1, math.ceil(dt / self._max_substep - 1e-9))
        h = dt / count
        q, dq = self._q, self._dq
        accel, advance = self._accel, self._advance
        for i in range(count):
            t0 = self._t + i * h
            a1 = accel(q, dq, t0, tau)
            v2 = dq + (0.5 * h) * a1
            a2 = accel(advance(q, dq, 0.5 * h), v2, t0 + 0.5 * h, tau)
            v3 = dq + (0.5 * h) * a2
            a3 = accel(advance(q, v2, 0.5 * h), v3, t0 + 0.5 * h, tau)
            v4 = dq + h * a3
            a4 = accel(advance(q, v3, h), v4, t0 + h, tau)
            q = advance(q, dq + 2.0 * v2 + 2.0 * v3 + v4, h / 6.0)
            dq = dq + (h / 6.0) * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(dq))):
            raise InvalidInputError(
                f"the plant state became non-finite at t = {self._t + dt:.6g} s (q {q.tolist()},"
                f" dq {dq.tolist()}); the torque or the step is too large"
            )
        self._q, self._dq, self._t = q, dq, self._t + dt
