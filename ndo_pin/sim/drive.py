"""The true plant's forward dynamics as one closure: q̈ = ABA(q, q̇, τ + ripple − friction + JᵀW).

Built once per model (``acceleration_function``), so that the RK4 stages of
``sim.Plant.advance`` make one Python call each. In the common case (tanh friction, no
ripple, no contact, zero offset) the closure is a single expression with Coulomb + viscous
friction inlined, the arithmetic of ``JointFriction.torque`` in its order (x + 0.0 == x, so
a zero offset drops out), hence bit-identical to calling it; the ``"band"`` form is inlined
alike (max then min: the values of np.clip).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
import pinocchio as pin

from ndo_pin.friction import JointFriction
from ndo_pin.sim.contacts import ContactForce
from ndo_pin.sim.ripple import CoggingRipple, SinusoidalRipple

__all__ = ["Acceleration", "acceleration_function", "contact_torque"]

Acceleration = Callable[[np.ndarray, np.ndarray, float, np.ndarray], np.ndarray]
"""(q [rad] (nq,), q̇ [rad/s] (nv,), t [s], τ [N·m] (nv,)) -> q̈ [rad/s²] (nv,)."""


def contact_torque(
    model: pin.Model,
    data: pin.Data,
    q: np.ndarray,
    t: float,
    contacts: Sequence[ContactForce],
    frame_ids: Sequence[int],
    wrenches: Sequence[np.ndarray],
) -> np.ndarray | None:
    """Σ J_fᵀ w_f over the contacts active at t [N·m], (nv,); ``None`` if none is."""
    torque = None
    for contact, frame_id, wrench in zip(contacts, frame_ids, wrenches, strict=True):
        if contact.active(t):
            jacobian = pin.computeFrameJacobian(model, data, q, frame_id, pin.LOCAL_WORLD_ALIGNED)
            part = jacobian.T @ wrench
            torque = part if torque is None else torque + part
    return torque


def acceleration_function(
    model: pin.Model,
    data: pin.Data,
    friction: JointFriction | None,
    ripples: Sequence[CoggingRipple | SinusoidalRipple],
    contacts: Sequence[ContactForce],
    frame_ids: Sequence[int],
    wrenches: Sequence[np.ndarray],
) -> Acceleration:
    """The plant's q̈ on ``model`` (which owns ``data``) under the given unknowns."""
    aba = pin.aba
    if isinstance(friction, JointFriction) and friction.form == "tanh":
        c, v, o = (np.array(x, float) for x in (friction.coulomb, friction.viscous,
                                                friction.offset))  # fmt: skip
        # 1/v_s as an (nv,) array: the same products as the scalar, without its conversion.
        inv, tanh = np.full(model.nv, 1.0 / friction.velocity_scale), np.tanh
        if not (ripples or contacts or o.any()):

            def accel(q, dq, t, tau):
                return aba(model, data, q, dq, tau - (c * tanh(dq * inv) + v * dq))

            return accel
        resist = lambda dq: c * tanh(dq * inv) + v * dq + o  # noqa: E731
    elif isinstance(friction, JointFriction):  # "band": clip(q̇/v_s, −1, 1)
        c, v, o = (np.array(x, float) for x in (friction.coulomb, friction.viscous,
                                                friction.offset))  # fmt: skip
        inv, low, high = (np.full(model.nv, x) for x in (1.0 / friction.velocity_scale, -1.0,
                                                          1.0))  # fmt: skip
        # np.clip's values without its Python wrapper, a fifth of a held arm's run
        lower, upper = np.maximum, np.minimum
        resist = lambda dq: c * upper(lower(dq * inv, low), high) + v * dq + o  # noqa: E731
    else:
        resist = None if friction is None else friction.torque

    def accel(q, dq, t, tau):
        for ripple in ripples:
            tau = tau + ripple.torque(q, t)
        if resist is not None:
            tau = tau - resist(dq)
        if contacts:
            external = contact_torque(model, data, q, t, contacts, frame_ids, wrenches)
            if external is not None:
                tau = tau + external
        return aba(model, data, q, dq, tau)

    return accel
