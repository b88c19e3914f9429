"""Matching a log's joints to a model's: names, order, and positions as Pinocchio's q."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pinocchio as pin

from ndo_pin.checks import real_array
from ndo_pin.errors import InvalidInputError, LogError
from ndo_pin.models.source import as_model

__all__ = ["column_order", "configuration", "model_joint_names", "positions"]


def model_joint_names(model: pin.Model | str) -> tuple[str, ...]:
    """The names of the model's joints that move, in velocity order (one per DOF); the
    model may be anything ``ndo_pin.load_model`` accepts.

    Raises:
        LogError: a joint with more than one DOF (free-flyer, spherical): a log holds one
            position per joint, so such a model cannot be matched to it.
    """
    model = as_model(model)
    names = []
    for index in range(1, model.njoints):
        joint = model.joints[index]
        if joint.nv == 0:
            continue
        if joint.nv != 1:
            raise LogError(
                f"expected 1-DOF joints to match a joint log, but joint {model.names[index]!r}"
                f" ({joint.shortname()}) has nv = {joint.nv}"
            )
        names.append(model.names[index])
    return tuple(names)


def column_order(
    log_names: tuple[str, ...], wanted: tuple[str, ...], drop_extra: bool, source: str
) -> np.ndarray:
    """Indices of ``wanted`` in ``log_names``.

    Raises:
        LogError: names the log lacks, or (unless ``drop_extra``) names only the log has;
            the message lists both.
    """
    position = {name: i for i, name in enumerate(log_names)}
    missing = [name for name in wanted if name not in position]
    extra = [name for name in log_names if name not in set(wanted)]
    if missing or (extra and not drop_extra):
        hint = " (pass drop_extra=True to ignore the extra ones)" if extra and not missing else ""
        raise LogError(
            f"{source}: the log's joints do not match the model's: missing {missing},"
            f" extra {extra}{hint}; model joints {list(wanted)}"
        )
    return np.array([position[name] for name in wanted], dtype=int)


def configuration(model: pin.Model | str, positions: np.ndarray) -> np.ndarray:
    """Pinocchio configurations (N, nq) from one position per joint (N, nv) [rad or m].

    Revolute and prismatic joints take the position as it is; an unbounded (continuous)
    revolute joint, whose configuration is (cos θ, sin θ), takes it from the angle θ.

    Raises:
        LogError: ``positions`` is not real numbers of shape (N, nv).
    """
    model = as_model(model)
    positions = _rows("positions", positions, model.nv, "one position per DOF")
    if model.nq == model.nv:
        return positions
    q = np.empty((len(positions), model.nq))
    for sq, sv, continuous in _joint_slices(model):
        if continuous:
            angle = positions[:, sv.start]
            q[:, sq.start], q[:, sq.start + 1] = np.cos(angle), np.sin(angle)
        else:
            q[:, sq] = positions[:, sv]
    return q


def positions(model: pin.Model | str, q: np.ndarray) -> np.ndarray:
    """One position per joint (N, nv) from Pinocchio configurations (N, nq): the inverse of
    :func:`configuration` (a continuous joint's angle is atan2(sin, cos)).

    Raises:
        LogError: ``q`` is not real numbers of shape (N, nq).
    """
    model = as_model(model)
    q = _rows("q", q, model.nq, "Pinocchio configurations")
    if model.nq == model.nv:
        return q
    out = np.empty((len(q), model.nv))
    for sq, sv, continuous in _joint_slices(model):
        if continuous:
            out[:, sv.start] = np.arctan2(q[:, sq.start + 1], q[:, sq.start])
        else:
            out[:, sv] = q[:, sq]
    return out


def _joint_slices(model: pin.Model) -> Iterator[tuple[slice, slice, bool]]:
    """Per joint: its slice of q, its slice of q̇, and whether it is continuous (an unbounded
    revolute joint: nq = 2, (cos θ, sin θ), for nv = 1)."""
    for joint in list(model.joints)[1:]:
        iq, iv = joint.idx_q, joint.idx_v
        yield slice(iq, iq + joint.nq), slice(iv, iv + joint.nv), joint.nq != joint.nv


def _rows(name: str, values, width: int, what: str) -> np.ndarray:
    """``values`` as a float array of shape (N, width), or a LogError naming what arrived."""
    try:
        rows = real_array(name, values, copy=False)
    except InvalidInputError as exc:  # strings, booleans, ragged rows
        raise LogError(str(exc)) from None
    if rows.ndim != 2 or rows.shape[1] != width:
        raise LogError(f"expected {name} of shape (N, {width}) ({what}), got shape {rows.shape}")
    return rows
