"""What an observer was told of a simulated log's true disturbance, and so what it is left with.

A recorded log's ``f_dis`` is the whole disturbance of eq. (3) as the NOMINAL model sees it:
f_dis = M q̈ + C q̇ + G − τ with the nominal terms, so it holds friction, payload, ripple,
contacts and the nominal model's error alike. An observer given a friction law τ_f
(``--friction``) or another model (``--identified``: its inertias, armature and friction)
estimates only the rest,

    f_left = f_dis − told,   told = ID_nom(q, q̇, q̈) − ID_obs(q, q̇, q̈) − τ_f,obs(q̇),

with ID(q, q̇, q̈) = RNEA + armature ∘ q̈ (inverse dynamics) of each model. That is what f̂
should be compared with; comparing it with the whole f_dis makes a good estimate look like a
failure. q̈ is not logged: it is the time derivative of the zero-phase low-passed velocity
(``ndo_pin.identification.filtering``), so ``told`` is exact for the friction and as good as
that q̈ for the model's part; a drawing aid, not a reference value.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ndo_pin.errors import InvalidInputError
from ndo_pin.friction import FrictionModel, friction_torque
from ndo_pin.identification.filtering import log_rate, lowpass
from ndo_pin.logs import JointLog, configuration

__all__ = ["told_disturbance"]


def _inverse_dynamics(model: pin.Model, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray):
    data = model.createData()
    rows = np.array([pin.rnea(model, data, *sample) for sample in zip(q, dq, ddq, strict=True)])
    return rows.reshape(len(q), model.nv) + np.asarray(model.armature) * ddq


def told_disturbance(
    log: JointLog,
    model: pin.Model,
    friction: FrictionModel | None = None,
    nominal: pin.Model | None = None,
    *,
    cutoff: float = 10.0,
) -> np.ndarray:
    """The part of ``log.f_dis`` an observer on ``model`` with ``friction`` was told [N·m].

    Args:
        log: a log matched to ``model`` (``log.for_model(model)``) with velocities.
        model: the observer's model.
        friction: the friction the observer was given, if any.
        nominal: the model the log's f_dis refers to, if not ``model`` (the URDF an
            identified model replaced).
        cutoff: low-pass cut-off of the velocity before it is differentiated [Hz].

    Returns:
        told (N, nv): f_dis − told is what the observer is left to estimate.

    Raises:
        InvalidInputError: a log without velocities, or whose joints are not the model's.
    """
    if log.dq is None or log.n != model.nv:
        raise InvalidInputError(
            f"expected a log with velocities of the model's {model.nv} joints, got"
            f" {log.n} joints{'' if log.dq is not None else ' and no velocities'}"
        )
    told = -friction_torque(friction, log.dq)
    if nominal is not None and nominal is not model:
        q = configuration(model, log.q)
        ddq = np.gradient(lowpass(log.dq, cutoff, log_rate(log.t, cutoff)), log.t, axis=0)
        told += _inverse_dynamics(nominal, q, log.dq, ddq)
        told -= _inverse_dynamics(model, q, log.dq, ddq)
    return told
