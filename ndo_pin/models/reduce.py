"""Reduced models: joints locked at a position, every frame kept (Pinocchio's
``buildReducedModel``), e.g. the Panda without its fingers (nv = 7)."""

from __future__ import annotations

import math
import numbers
from collections.abc import Iterable, Mapping

import pinocchio as pin

from ndo_pin.errors import ModelError

__all__ = ["PANDA_FINGER_JOINTS", "lock_joints"]

PANDA_FINGER_JOINTS = ("panda_finger_joint1", "panda_finger_joint2")


def _positions(spec: Iterable[str] | Mapping[str, float] | str) -> dict[str, float | None]:
    if isinstance(spec, str):
        return {spec: None}
    if isinstance(spec, Mapping):
        return dict(spec)
    try:
        names = list(spec)
    except TypeError:
        raise ModelError(
            f"expected lock_joints as joint names or a {{name: position}} mapping, got {spec!r}"
        ) from None
    if not all(isinstance(name, str) for name in names):
        raise ModelError(f"expected lock_joints as joint names (strings), got {names!r}")
    return dict.fromkeys(names)


def lock_joints(
    model: pin.Model, spec: Iterable[str] | Mapping[str, float] | str, source: str = "model"
) -> pin.Model:
    """A model with the named joints fixed, keeping every frame.

    Args:
        model: the full model.
        spec: joint names (locked at their neutral position) or {name: position [rad or m]}
            for one-coordinate joints.
        source: name used in messages.

    Returns:
        The reduced model (a new object; ``model`` is unchanged).

    Raises:
        ModelError: an unknown joint (the message lists the model's), a joint given twice,
            a position that is not a finite number, or a joint with several coordinates
            given a position.
    """
    positions = _positions(spec)
    if not positions:
        return model
    known = [model.names[j] for j in range(1, model.njoints)]
    q_ref = pin.neutral(model)
    ids = []
    for name, value in positions.items():
        if not isinstance(name, str) or not model.existJointName(name):
            raise ModelError(f"{source}: expected lock_joints among {known}, got {name!r}")
        joint = model.getJointId(name)
        ids.append(joint)
        if value is None:
            continue
        if model.nqs[joint] != 1:
            raise ModelError(
                f"{source}: joint '{name}' has {model.nqs[joint]} coordinates; lock it by name"
                " alone (at its neutral position)"
            )
        if isinstance(value, bool) or not isinstance(value, numbers.Real):
            raise ModelError(f"{source}: expected a number to lock '{name}' at, got {value!r}")
        if not math.isfinite(float(value)):
            raise ModelError(f"{source}: expected a finite position for '{name}', got {value!r}")
        q_ref[model.idx_qs[joint]] = float(value)
    return pin.buildReducedModel(model, sorted(ids), q_ref)
