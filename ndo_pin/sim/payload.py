"""An unknown payload: extra mass and inertia rigidly attached at a frame of a model copy.

The payload is real rigid-body inertia added to the plant's model (Pinocchio's
``appendBodyToJoint``), not a force applied from outside, so it loads every joint through
M(q), C(q, q̇) and G(q) exactly as a grasped object would.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ndo_pin.errors import InvalidInputError, ModelError

__all__ = ["Payload", "with_payload"]


@dataclass(frozen=True)
class Payload:
    """A rigid payload held at a frame.

    Attributes:
        mass: payload mass [kg], ≥ 0 (0 means no payload).
        frame: name of the model frame the payload is fixed to.
        com: payload mass centre in that frame's axes, relative to its origin [m], (3,).
        inertia: principal moments about the mass centre, along the frame's axes [kg·m²],
            (3,); zeros make a point mass.
        attach_time: when the plant picks the payload up [s], ≥ 0; 0 for "held from the
            start". The plant switches models at the first control instant at or after it,
            keeping q and q̇ (the payload takes the frame's velocity at once).
    """

    mass: float = 0.0
    frame: str = "tip"
    com: tuple[float, float, float] = (0.0, 0.0, 0.0)
    inertia: tuple[float, float, float] = (0.0, 0.0, 0.0)
    attach_time: float = 0.0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.mass) and self.mass >= 0.0):
            raise InvalidInputError(f"expected a payload mass >= 0 [kg], got {self.mass!r}")
        if len(self.com) != 3 or len(self.inertia) != 3:
            raise InvalidInputError(
                f"expected com and inertia of 3 numbers each, got {self.com!r}, {self.inertia!r}"
            )
        if not (math.isfinite(self.attach_time) and self.attach_time >= 0.0):
            raise InvalidInputError(
                f"expected a payload attach_time >= 0 [s], got {self.attach_time!r}"
            )
        if min(self.inertia) < 0.0:
            raise InvalidInputError(f"expected principal moments >= 0, got {self.inertia!r}")


def with_payload(model: pin.Model, payload: Payload) -> pin.Model:
    """A copy of ``model`` carrying ``payload``; the input model is left unchanged.

    Args:
        model: the nominal model.
        payload: what to attach, and where.

    Returns:
        A new ``pin.Model`` (call ``createData()`` on it; old Data objects do not fit it).

    Raises:
        ModelError: the model has no frame called ``payload.frame``.
    """
    if not model.existFrame(payload.frame):
        names = [frame.name for frame in model.frames]
        raise ModelError(f"expected a frame named {payload.frame!r} in the model, got {names}")
    actual = pin.Model(model)
    if payload.mass == 0.0:
        return actual
    frame = actual.frames[actual.getFrameId(payload.frame)]
    body = pin.Inertia(
        payload.mass, np.array(payload.com, dtype=float), np.diag(np.array(payload.inertia))
    )
    actual.appendBodyToJoint(frame.parentJoint, body, frame.placement)
    return actual
