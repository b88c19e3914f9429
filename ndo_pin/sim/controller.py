"""Control laws on the NOMINAL model for the simulator, optionally compensated by an estimate.

Computed torque (the paper's):

    τ = M(q) (q̈_d + K_d ė + K_p e) + C(q, q̇) q̇ + G(q) − f̂,     e = q_d − q

(one RNEA call: RNEA(q, q̇, a) = M a + C q̇ + G). Without an estimate, f̂ = 0. With f̂ = f_dis
the closed loop is ë + K_d ė + K_p e = 0 exactly (sign of eq. 3: M q̈ + C q̇ + G = τ + f_dis).

Joint impedance (how a Franka holds a pose: libfranka's joint impedance example, with the
robot adding gravity):

    τ = K e + D ė + C(q, q̇) q̇ + G(q),     K, D diagonal [N·m/rad], [N·m·s/rad]

A computed-torque hold multiplies the error by M(q), so a deflection of joint i asks every
joint j for M_ji/M_ii of joint i's extra torque; a diagonal K asks for none. A residual sees
the difference where friction holds a joint still (docs/identification.md §6).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Protocol

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from ndo_pin.errors import GainError

if TYPE_CHECKING:
    from ndo_pin.sim.engine import Controller  # (k, q, q̇) -> τ_k

__all__ = [
    "ComputedTorqueController",
    "JointImpedanceController",
    "TrackingController",
    "joint_gains",
]


class TrackingController(Protocol):
    """What ``simulate`` takes as ``controller=``: a law for a sampled reference."""

    def tracking(
        self, q_des: np.ndarray, dq_des: np.ndarray, ddq_des: np.ndarray
    ) -> Controller: ...


def joint_gains(name: str, value: float | ArrayLike, nv: int) -> float | np.ndarray:
    """A positive gain as given: a float, or an (nv,) array for per-joint gains.

    Raises:
        GainError: not positive and finite, or not one value per joint.
    """
    try:
        array = None if isinstance(value, str) else np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        array = None
    if array is None or array.shape not in ((), (nv,)):
        raise GainError(f"expected {name} as a positive number or {nv} of them, got {value!r}")
    if not (np.all(np.isfinite(array)) and np.all(array > 0.0)):
        raise GainError(f"expected a positive finite {name}, got {value!r}")
    return float(array) if array.shape == () else array


class ComputedTorqueController:
    """τ = M(q)(q̈_d + K_d ė + K_p e) + C q̇ + G − f̂ on the nominal model.

    Args:
        model: the nominal model (kept by reference; the controller owns its Data). Needs
            nq == nv (the error e = q_d − q is a plain difference).
        kp: proportional gain K_p [1/s²]: a positive scalar (every joint) or one per joint
            (nv,).
        kd: derivative gain K_d [1/s]: a positive scalar or (nv,).
    """

    def __init__(self, model: pin.Model, kp: float | ArrayLike, kd: float | ArrayLike) -> None:
        self._model, self._data = model, model.createData()
        self._kp, self._kd = (
            joint_gains(name, value, model.nv) for name, value in (("kp", kp), ("kd", kd))
        )

    @property
    def model(self) -> pin.Model:
        """The nominal model."""
        return self._model

    def torque(
        self,
        q: ArrayLike,
        dq: ArrayLike,
        q_des: ArrayLike,
        dq_des: ArrayLike,
        ddq_des: ArrayLike,
        f_hat: ArrayLike | None = None,
    ) -> np.ndarray:
        """The torque to hold over the next period [N·m], (nv,).

        Args:
            q, dq: measured state [rad], [rad/s], (nv,).
            q_des, dq_des, ddq_des: desired state and acceleration, (nv,).
            f_hat: disturbance estimate [N·m], (nv,), subtracted; ``None`` for none.
        """
        q, dq = np.asarray(q, dtype=float), np.asarray(dq, dtype=float)
        command = ddq_des + self._kd * (dq_des - dq) + self._kp * (q_des - q)
        tau = pin.rnea(self._model, self._data, q, dq, command)
        return tau if f_hat is None else tau - f_hat

    def tracking(self, q_des: np.ndarray, dq_des: np.ndarray, ddq_des: np.ndarray) -> Controller:
        """The engine's control law for a sampled reference: ``(k, q, q̇) -> τ_k``.

        Args:
            q_des, dq_des, ddq_des: the reference at t_k, each (N, nv) [rad, rad/s, rad/s²].

        Returns:
            τ_k = RNEA(q, q̇, q̈_d,k + K_d (q̇_d,k − q̇) + K_p (q_d,k − q)) [N·m], (nv,), with
            no estimate subtracted (the engine does that).
        """
        model, data, rnea = self._model, self._data, pin.rnea
        # Gains as (nv,) arrays: the same products per element, cheaper than a scalar each call.
        kp, kd = (np.full(model.nv, 1.0) * gain for gain in (self._kp, self._kd))

        rows = list(zip(q_des, dq_des, ddq_des, strict=True))  # a list indexes faster

        def torque(k: int, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
            q_d, dq_d, ddq_d = rows[k]
            command = ddq_d + kd * (dq_d - dq) + kp * (q_d - q)
            return rnea(model, data, q, dq, command)

        return torque


class JointImpedanceController:
    """τ = K (q_d − q) + D (q̇_d − q̇) + C q̇ + G on the nominal model (module docstring).

    Args:
        model: the nominal model (kept by reference; the controller owns its Data); nq == nv.
        stiffness: K [N·m/rad] (N/m on a prismatic joint), a positive scalar or (nv,).
        damping: D [N·m·s/rad], a positive scalar or (nv,).

    Raises:
        GainError: a stiffness or damping that is not positive and finite, or not one per
            joint.
    """

    def __init__(
        self, model: pin.Model, stiffness: float | ArrayLike, damping: float | ArrayLike
    ) -> None:
        self._model, self._data = model, model.createData()
        self._k, self._d = (
            np.full(model.nv, 1.0) * joint_gains(name, value, model.nv)
            for name, value in (("stiffness", stiffness), ("damping", damping))
        )

    @property
    def model(self) -> pin.Model:
        """The nominal model."""
        return self._model

    def tracking(self, q_des: np.ndarray, dq_des: np.ndarray, ddq_des: np.ndarray) -> Controller:
        """The engine's control law for a sampled reference: ``(k, q, q̇) -> τ_k`` [N·m], (nv,).

        Args:
            q_des, dq_des: the reference at t_k, each (N, nv) [rad, rad/s]; ddq_des is not
                used (an impedance asks for no acceleration), taken for the same signature.
        """
        model, data, rnea, k, d = self._model, self._data, pin.rnea, self._k, self._d
        rows = list(zip(q_des, dq_des, strict=True))
        zero = np.zeros(model.nv)

        def torque(i: int, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
            q_d, dq_d = rows[i]
            return rnea(model, data, q, dq, zero) + k * (q_d - q) + d * (dq_d - dq)

        return torque
