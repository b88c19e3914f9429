"""Physical checks that Pinocchio does not make, on a URDF's links and on a built model.

Pinocchio accepts a negative mass or an inertia that is not positive semidefinite and then
returns a mass matrix that is not positive definite. Errors (impossible values) raise
:class:`~ndo_pin.errors.ModelError` (:class:`~ndo_pin.errors.UrdfError` when the file's
element is named); what real published and identified models have (a zero principal moment,
the triangle inequality violated) is an :class:`~ndo_pin.errors.NdoWarning`, an error with
``strict=True``, and repaired by ``balance_inertia`` (see :mod:`ndo_pin.models.inertia`).
"""

from __future__ import annotations

import sys
import warnings
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin

from ndo_pin.errors import ModelError, NdoWarning, UrdfError
from ndo_pin.models.inertia import balanced_inertia, judge_inertia
from ndo_pin.models.urdf_inertials import LinkInertial

__all__ = [
    "MAX_DOF",
    "balance_links",
    "balance_model",
    "check_limits",
    "check_links",
    "check_model",
    "check_size",
]

MAX_DOF = 128  # nv; createData needs memory growing like nv³ (4 GB at nv = 400)


_PACKAGE = str(Path(__file__).resolve().parents[1])


def _report(message: str, strict: bool, error: type[ModelError]) -> None:
    if strict:
        raise error(f"{message} (strict=True refuses what would be a warning)")
    # Point the warning at the first caller outside ndo_pin, whatever the call depth.
    frame, level = sys._getframe(1), 2
    while frame is not None and frame.f_code.co_filename.startswith(_PACKAGE):
        frame, level = frame.f_back, level + 1
    warnings.warn(message, NdoWarning, stacklevel=level)


def check_links(
    inertials: dict[str, LinkInertial], path, strict: bool = False, static: frozenset = frozenset()
) -> None:
    """Judge every link's inertial in the file.

    Args:
        inertials: the file's inertials by link name.
        path: the file, for the messages.
        strict: raise instead of warning.
        static: links that never move (welded to a fixed base): their impossible inertias
            are warnings, because they never enter the dynamics.

    Raises:
        UrdfError: a link's mass or inertia is impossible, or (``strict``) suspicious.

    Warns:
        NdoWarning: a zero principal moment or the triangle inequality violated, naming the
            link and the amount.
    """
    for name, link in inertials.items():
        verdict = judge_inertia(link.mass, link.inertia)
        where = f"{path}: link '{name}' <inertial>"
        if verdict.error and name in static:
            message = f"{verdict.error}; ignored: welded to the fixed base, the link never moves"
            _report(f"{where}: {message}", strict, UrdfError)
        elif verdict.error:
            raise UrdfError(f"{where}: {verdict.error}")
        elif verdict.warning:
            _report(f"{where}: {verdict.warning}", strict, UrdfError)


def balance_links(root: ET.Element, inertials: dict[str, LinkInertial]) -> list[str]:
    """Replace, in the document, the inertia of every suspicious link by the balanced one.

    Returns:
        The names of the links changed (their mass, centre of mass and trace are kept).
    """
    changed = []
    for link in root.findall("link"):
        value = inertials.get(link.get("name"))
        if value is None or judge_inertia(value.mass, value.inertia).warning is None:
            continue
        moment = repr(float(balanced_inertia(value.inertia)[0, 0]))
        element = link.find("inertial/inertia")
        element.attrib.update(ixx=moment, iyy=moment, izz=moment, ixy="0", ixz="0", iyz="0")
        changed.append(link.get("name"))
    return changed


def balance_model(model: pin.Model) -> tuple[pin.Model, list[str]]:
    """A copy of ``model`` whose suspicious body inertias are balanced.

    Returns:
        (the copy, the names of the joints whose bodies changed).
    """
    model = model.copy()
    changed = []
    for j in range(1, model.njoints):
        body = model.inertias[j]
        if judge_inertia(body.mass, np.array(body.inertia)).warning:
            model.inertias[j] = pin.Inertia(body.mass, body.lever, balanced_inertia(body.inertia))
            changed.append(model.names[j])
    return model, changed


def check_size(model: pin.Model, source: str = "model") -> None:
    """Raise a ModelError if nv exceeds :data:`MAX_DOF`, before anyone calls ``createData``
    (its memory grows like nv³)."""
    if model.nv > MAX_DOF:
        raise ModelError(
            f"{source}: expected at most {MAX_DOF} degrees of freedom, got nv={model.nv}"
            f" (Pinocchio's Data would need memory growing like nv³); lock joints with"
            " load_model(..., lock_joints=[...])"
        )


def check_limits(model: pin.Model, source: str = "model") -> None:
    """Raise a ModelError naming the first joint whose lower position limit exceeds its upper."""
    lower, upper = model.lowerPositionLimit, model.upperPositionLimit
    bad = np.flatnonzero(lower > upper)
    if bad.size:
        index = int(bad[0])
        joint = next(
            model.names[j]
            for j in range(1, model.njoints)
            if model.idx_qs[j] <= index < model.idx_qs[j] + model.nqs[j]
        )
        raise ModelError(
            f"{source}: joint '{joint}' has lower limit {float(lower[index])!r} above its upper"
            f" limit {float(upper[index])!r}; expected lower <= upper"
        )


def _massless_joints(model: pin.Model, mass_matrix: np.ndarray) -> list[str]:
    diagonal = np.diag(mass_matrix)
    names = []
    for j in range(1, model.njoints):
        span = diagonal[model.idx_vs[j] : model.idx_vs[j] + model.nvs[j]]
        if np.any(span <= 1e-12 * max(float(np.abs(diagonal).max()), 1e-300)):
            names.append(model.names[j])
    return names


def check_model(
    model: pin.Model,
    source: str = "model",
    n_poses: int = 16,
    seed: int = 0,
    *,
    strict: bool = False,
    bodies: bool = True,
) -> None:
    """Check a built model's size, limits, body inertias and that M(q) ≻ 0 at sample poses.

    Args:
        model: the Pinocchio model.
        source: name used in messages.
        n_poses: random configurations tried besides the neutral one.
        seed: seed of those configurations, so the check is deterministic.
        strict: turn the warnings about body inertias into errors.
        bodies: judge the body inertias (off when the file's links were judged already).

    Raises:
        ModelError: nv = 0 or nv > :data:`MAX_DOF`, a joint's lower limit above its upper
            one, a body's mass or inertia is impossible, or M is not positive definite.

    Warns:
        NdoWarning: a body with a zero principal moment or violating the triangle
            inequality (naming the body's joint and the amount).
    """
    if model.nv == 0:
        raise ModelError(f"{source}: expected a model with at least one degree of freedom, nv=0")
    check_size(model, source)
    check_limits(model, source)
    for j in range(1, model.njoints):
        inertia = model.inertias[j]
        verdict = judge_inertia(float(inertia.mass), np.array(inertia.inertia))
        where = f"{source}: body of joint '{model.names[j]}'"
        if verdict.error:
            raise ModelError(f"{where}: {verdict.error}")
        if bodies and verdict.warning:
            _report(f"{where}: {verdict.warning}", strict, ModelError)
    _check_mass_matrix(model, source, n_poses, seed)


def _check_mass_matrix(model: pin.Model, source: str, n_poses: int, seed: int) -> None:
    data = model.createData()
    rng = np.random.default_rng(seed)
    poses = [pin.neutral(model)] + [_random_configuration(model, rng) for _ in range(n_poses)]
    for q in poses:
        with np.errstate(all="ignore"):
            mass_matrix = pin.crba(model, data, q)
        where = f"at q = {np.round(q, 4).tolist()}"
        if not np.all(np.isfinite(mass_matrix)):
            raise ModelError(
                f"{source}: expected a finite mass matrix M(q), got non-finite entries {where}"
                " (masses, inertias or joint origins too large for double precision)"
            )
        scale = float(np.abs(mass_matrix).max())
        eigenvalues = np.linalg.eigvalsh(mass_matrix / scale) * scale if scale else np.zeros(1)
        if eigenvalues[0] <= 1e-12 * max(abs(eigenvalues[-1]), 1e-300):
            massless = _massless_joints(model, mass_matrix)
            hint = (
                f"; joints {massless} move no mass: lock them with"
                f" load_model(..., lock_joints={massless})"
                if massless
                else ""
            )
            raise ModelError(
                f"{source}: expected a positive definite mass matrix M(q), got smallest"
                f" eigenvalue {eigenvalues[0]:.3g} {where}{hint}"
            )


def _random_configuration(model: pin.Model, rng: np.random.Generator) -> np.ndarray:
    """A configuration within finite joint limits (±π elsewhere), drawn from ``rng``."""
    lower = np.where(np.isfinite(model.lowerPositionLimit), model.lowerPositionLimit, -np.pi)
    upper = np.where(np.isfinite(model.upperPositionLimit), model.upperPositionLimit, np.pi)
    lower, upper = np.maximum(lower, -np.pi), np.minimum(upper, np.pi)
    upper = np.maximum(upper, lower)
    q = lower + rng.random(model.nq) * (upper - lower)
    # Quaternions and other Lie-group coordinates must be projected back onto their group.
    return pin.normalize(model, q)
