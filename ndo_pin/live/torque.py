"""Computed torque with the observer's compensation, for a robot that adds gravity itself.

A Franka in torque control applies τ_cmd + G_robot(q): its firmware compensates gravity
with its own model (franky-sim does the same with its own Pinocchio model). The law
wanted on the total torque is the paper's (``ndo_pin.sim.controller``)

    τ = RNEA(q, q̇, q̈_d + K_d ė + K_p e) − f̂,     e = q_d − q,

so the command sent is τ − G(q) with the NOMINAL model's gravity: what the robot adds
beyond it (G_robot − G, e.g. a hand the URDF lacks) is one more part of the disturbance
the observer sees, since its τ is the measured total (``tau_J``). The reference is sampled
once, at 1 kHz on the robot's clock from the motion's start, so a cycle only indexes rows.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ndo_pin.checks import finite_number
from ndo_pin.errors import InvalidInputError
from ndo_pin.sim.controller import joint_gains
from ndo_pin.sim.reference import Reference

__all__ = ["SAMPLE_PERIOD", "TorqueLaw"]

SAMPLE_PERIOD = 1e-3  # [s]: the Franka's control period


class TorqueLaw:
    """τ_cmd(t, q, q̇, f̂) = RNEA(q, q̇, q̈_d + K_d ė + K_p e) − f̂ − G(q) (module docstring).

    Args:
        model: the nominal model (nq == nv); the law owns its own Data.
        reference: q_d(t), with ``sample(t)`` (``ndo_pin.sim.reference``), t from the
            motion's start [s].
        duration: how long the reference runs [s]; it holds its last row after that.
        kp: K_p [1/s²], a positive number or (nv,).
        kd: K_d [1/s], a positive number or (nv,).
        compensate: subtract the observer's f̂ (the paper's NDO compensation) or not.
    """

    def __init__(
        self,
        model: pin.Model,
        reference: Reference,
        duration: float,
        *,
        kp: float = 100.0,
        kd: float = 20.0,
        compensate: bool = True,
    ) -> None:
        if model.nq != model.nv:
            raise InvalidInputError(f"expected nq == nv, got nq = {model.nq}, nv = {model.nv}")
        duration = finite_number("duration", duration, "[s]")
        if duration <= 0.0:
            raise InvalidInputError(f"expected duration > 0 [s], got {duration!r}")
        if reference.nv != model.nv:
            raise InvalidInputError(
                f"expected a reference of {model.nv} joints, got {reference.nv}"
            )
        self.model, self._data = model, model.createData()
        self.kp = np.full(model.nv, 1.0) * joint_gains("kp", kp, model.nv)
        self.kd = np.full(model.nv, 1.0) * joint_gains("kd", kd, model.nv)
        self.compensate = bool(compensate)
        self.duration = duration
        t = np.arange(round(duration / SAMPLE_PERIOD) + 1) * SAMPLE_PERIOD
        self.q_d, self.dq_d, self.ddq_d = (np.ascontiguousarray(a) for a in reference.sample(t))
        self._last = len(t) - 1
        self._command = np.zeros(model.nv)

    @property
    def start(self) -> np.ndarray:
        """q_d(0) [rad], (nv,): where the arm must be when the law takes over."""
        return self.q_d[0].copy()

    def row(self, elapsed: float) -> int:
        """The reference row of ``elapsed`` seconds since the motion's start."""
        k = int(elapsed / SAMPLE_PERIOD + 0.5)
        return k if k < self._last else self._last

    def __call__(self, k: int, q: np.ndarray, dq: np.ndarray, f_hat: np.ndarray) -> np.ndarray:
        """The command for reference row ``k`` [N·m], (nv,): a preallocated array that the
        next call overwrites."""
        a = self.ddq_d[k] + self.kd * (self.dq_d[k] - dq) + self.kp * (self.q_d[k] - q)
        model, data = self.model, self._data
        out = self._command
        gravity = pin.computeGeneralizedGravity(model, data, q)  # data.g, which RNEA leaves be
        np.subtract(pin.rnea(model, data, q, dq, a), gravity, out=out)
        if self.compensate:
            out -= f_hat
        return out
