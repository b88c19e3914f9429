"""Reading an identification file's contents back: every key present, every number physical.

A file that loads must give a model that ``check_model`` accepts: per body ten finite
dynamic parameters whose pseudo-inertia is positive semidefinite (``consistency``: a
non-negative mass, a real mass distribution), one finite armature ≥ 0 per joint, finite
friction and parameters. Anything else is refused with an :class:`InvalidInputError` that
names the file, the key and, for a body, its joint.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from ndo_pin.errors import InvalidInputError, NdoError
from ndo_pin.friction import JointFriction
from ndo_pin.identification.consistency import pseudo_inertia

__all__ = ["KEYS", "Stored", "read_contents"]

KEYS = ("format", "joints", "bodies", "armature", "friction", "parameters", "report")
_SLACK = 1e-9  # relative tolerance of a pseudo-inertia eigenvalue below zero (rounding)


class Stored(NamedTuple):
    """The checked contents: θ of the bodies (10·nb,), armature (nv,), friction or None,
    parameter names (p,) and values (p,), the report as a mapping."""

    theta: np.ndarray
    armature: np.ndarray
    friction: JointFriction | None
    names: tuple[str, ...]
    values: np.ndarray
    report: dict[str, Any]


def _numbers(path: Path, key: str, value: Any, count: int) -> np.ndarray:
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        array = None
    if array is None or array.shape != (count,) or not np.all(np.isfinite(array)):
        raise InvalidInputError(
            f"{path}: expected {key} as {count} finite numbers, got {str(value)[:80]}"
        )
    return array


def _body(path: Path, joint: str, body: Any) -> np.ndarray:
    where = f"'bodies' entry of joint {joint!r}"
    if not isinstance(body, dict) or "dynamic_parameters" not in body:
        raise InvalidInputError(f"{path}: expected the {where} with 'dynamic_parameters'")
    if body.get("joint", joint) != joint:
        raise InvalidInputError(
            f"{path}: expected the {where} to name that joint, got {body.get('joint')!r}"
        )
    theta = _numbers(path, f"{where}: 'dynamic_parameters'", body["dynamic_parameters"], 10)
    J = pseudo_inertia(theta)
    values = np.linalg.eigvalsh(0.5 * (J + J.T))
    if theta[0] < 0.0 or values.min() < -_SLACK * max(abs(values).max(), 1.0):
        raise InvalidInputError(
            f"{path}: expected a physical body in the {where} (mass >= 0, pseudo-inertia"
            f" positive semidefinite), got mass {theta[0]:.6g} kg and pseudo-inertia"
            f" eigenvalues {np.round(values, 9).tolist()}"
        )
    return theta


def read_contents(path: Path, data: dict[str, Any], joints: list[str]) -> Stored:
    """Check the decoded file against the nominal model's ``joints`` (nv,).

    Raises:
        InvalidInputError: a missing key, a body count other than the joints', a body that
            is not physical, negative or non-finite armature, bad friction or parameters.
    """
    missing = [key for key in KEYS if key not in data]
    if missing:
        raise InvalidInputError(f"{path}: expected the keys {list(KEYS)}, missing {missing}")
    if data["joints"] != joints:
        raise InvalidInputError(
            f"{path}: expected the joints {data['joints']} of the file, the model has {joints}"
        )
    bodies = data["bodies"]
    if not isinstance(bodies, list) or len(bodies) != len(joints):
        count = len(bodies) if isinstance(bodies, list) else type(bodies).__name__
        raise InvalidInputError(
            f"{path}: expected 'bodies' as {len(joints)} entries (one per joint), got {count}"
        )
    theta = np.concatenate([_body(path, j, b) for j, b in zip(joints, bodies, strict=True)])
    armature = _numbers(path, "'armature'", data["armature"], len(joints))
    if np.any(armature < 0.0):
        raise InvalidInputError(
            f"{path}: expected 'armature' >= 0 [kg·m²] per joint, got {armature.tolist()}"
        )
    friction = None
    if data["friction"] is not None:
        try:
            friction = JointFriction.from_dict(data["friction"])
        except (NdoError, TypeError, ValueError) as exc:
            raise InvalidInputError(f"{path}: 'friction': {exc}") from None
        if len(friction.coulomb) != len(joints):
            raise InvalidInputError(
                f"{path}: expected 'friction' for {len(joints)} joints, got {len(friction.coulomb)}"
            )
    parameters = data["parameters"]
    if not isinstance(parameters, dict):
        raise InvalidInputError(f"{path}: expected 'parameters' as a name -> value mapping")
    names = tuple(parameters)
    values = _numbers(path, "'parameters'", [parameters[n] for n in names], len(names))
    if not isinstance(data["report"], dict):
        raise InvalidInputError(f"{path}: expected 'report' as a mapping")
    return Stored(theta, armature, friction, names, values, data["report"])
