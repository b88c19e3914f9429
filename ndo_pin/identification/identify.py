"""``identify``: inertial parameters, rotor inertia and friction from free-motion logs.

The pipeline, for logs of a robot moving freely (no contact, no unknown load):

1. ``parallel``: W and τ from the log's samples, both low-passed by the same zero-phase
   filter, edges trimmed, decimated;
2. ``regressor``: τ = W(q, q̇, q̈) θ with θ = [10 per body | armature | viscous | Coulomb |
   offset] (the terms asked for), stacked over all samples of all logs into the R factor
   normal equations, chunk by chunk (``normal``: memory O(nv·p²), not O(N));
3. ``excitation``: base parameters, condition number, unexcited parameters;
4. ``consistency``: the physically consistent, regularised least squares (one SDP);
5. the report: RMS torque error per joint on the fitting and held-out logs, identified and
   nominal.

Parameter scales s (which set what "near the URDF" means for the regularisation): for a
body of nominal mass m (at least 0.1 kg) and a length ℓ = 0.1 m, s = m for the mass, m·ℓ for
the first moments, m·ℓ² for the inertias; 0.1 kg·m² for an armature; 1 N·m·s/rad, 1 N·m and
1 N·m for viscous, Coulomb and offset.
"""

from __future__ import annotations

import warnings
from collections.abc import Iterable, Sequence
from dataclasses import replace

import numpy as np
import pinocchio as pin

from ndo_pin.checks import finite_number
from ndo_pin.errors import IdentificationError, InvalidInputError, ModelError
from ndo_pin.friction import JointFriction
from ndo_pin.identification.consistency import solve
from ndo_pin.identification.excitation import (
    ExcitationWarning,
    excitation,
    excitation_problems,
)
from ndo_pin.identification.normal import NormalEquations
from ndo_pin.identification.parallel import filtered_rows
from ndo_pin.identification.regressor import (
    Terms,
    inertial_parameters,
    parse_friction,
)
from ndo_pin.identification.result import Identification, IdentificationReport, apply_parameters
from ndo_pin.identification.velocity_scale import search_velocity_scale
from ndo_pin.logs import JointLog, configuration
from ndo_pin.logs.drive_gains import DriveGains, require_torques
from ndo_pin.logs.plausibility import REFUSED_RATIO, warn_torque_units
from ndo_pin.models.source import as_model
from ndo_pin.models.validation import check_model

__all__ = ["identify", "log_arrays"]

_LENGTH = 0.1  # [m], the characteristic body size of the parameter scales


def log_arrays(log: JointLog, model: pin.Model) -> tuple[np.ndarray, ...]:
    """(t, positions, dq or None, tau) of a JointLog, in the model's joint order.

    Positions are one per joint, (N, nv) (``ndo_pin.logs.configuration`` makes Pinocchio's q).

    Raises:
        InvalidInputError: not a JointLog.
        LogError: joints that do not match the model's.
    """
    if not isinstance(log, JointLog):
        raise InvalidInputError(f"expected a JointLog, got {type(log).__name__}")
    require_torques(log, "identify")
    log = log.for_model(model)
    return log.t, log.q, log.dq, log.tau


def _scales(model: pin.Model, terms: Terms) -> np.ndarray:
    parts = []
    if terms.inertia:
        unit = np.array([1.0, *[_LENGTH] * 3, *[_LENGTH**2] * 6])
        for i in range(1, model.njoints):
            parts.append(max(model.inertias[i].mass, 0.1) * unit)
    groups = {"armature": 0.1, "viscous": 1.0, "coulomb": 1.0, "offset": 1.0}
    for group in (["armature"] if terms.armature else []) + list(terms.friction):
        parts.append(np.full(model.nv, groups[group]))
    return np.concatenate(parts)


def _prior(model: pin.Model, terms: Terms) -> np.ndarray:
    parts = [inertial_parameters(model)] if terms.inertia else []
    if terms.armature:
        parts.append(np.asarray(model.armature, dtype=float))
    parts += [np.zeros(model.nv) for _ in terms.friction]
    return np.concatenate(parts)


def _equations(model, data, terms, arrays, scale, cutoff, stride) -> NormalEquations:
    """The normal equations of all logs: F[τ − τ_known] against F[W] (``parallel``)."""
    equations = NormalEquations(model.nv, scale)
    for t, positions, dq, tau in arrays:
        for W, y in filtered_rows(
            model, data, terms, t, positions, dq, tau, cutoff=cutoff, stride=stride
        ):
            equations.add(W, y)
    return equations


def _floats(values: np.ndarray) -> tuple[float, ...]:
    return tuple(float(x) for x in values)


def identify(
    model: pin.Model | str,
    logs: JointLog | Sequence[JointLog],
    *,
    friction: str | None = "coulomb_viscous_offset",
    armature: bool = True,
    inertia: bool = True,
    validate: JointLog | Sequence[JointLog] = (),
    velocity_scale: float | None = None,
    cutoff: float = 10.0,
    regularization: float = 1e-6,
    stride: int | None = None,
    drive_gains: DriveGains | None = None,
) -> Identification:
    """Identify a robot's dynamics from logs of free motion.

    Args:
        model: the nominal model (a ``pinocchio.Model``, a name or a URDF path); not modified.
        logs: one JointLog or several, of free motion (no contact, no unknown load).
        friction: the friction terms to identify, joined by '_' from "viscous", "coulomb"
            (smooth, tanh(q̇/v_s)) and "offset"; None for none.
        armature: identify a rotor inertia per joint (else the model's armature is kept).
        inertia: identify the 10 parameters of every body (else the model's are kept).
        validate: held-out logs, reported but not fitted.
        velocity_scale: v_s of the Coulomb term [rad/s]; None to choose it from the data
            (``velocity_scale``: a search on held-out samples of the logs).
        cutoff: the zero-phase Butterworth cut-off of W and τ [Hz] (``parallel``).
        regularization: ρ [N·m²] toward the nominal parameters (``consistency``).
        stride: keep every stride-th filtered sample; None for ≥ 10 per cut-off period.
        drive_gains: for logs of motor currents (a UR's, an xArm's): τ = k ∘ (i − i₀) on
            every log that has currents (``JointLog.with_drive_gains``); kept in the result
            (and its file) so that the identified model's torques stay in the same units.

    Returns:
        An :class:`Identification`.

    Raises:
        InvalidInputError: no logs, not JointLogs, unknown friction terms, a
            ``velocity_scale`` not > 0, a ``regularization`` < 0 (or 0 where the logs leave
            parameters undetermined).
        LogError: a log whose joints do not match the model's.
        IdentificationError: torques over 1000× the model's gravity torque (not N·m of this
            robot), the convex program failed, or its model fails ``check_model``.

    Warns:
        ExcitationWarning: logs that stand still, visit too few poses, or leave most
            parameters unexcited (also in ``report.warnings``).
        UnitWarning: torques that look like currents (``ndo_pin.logs.plausibility``).
    """
    robot = str(model) if isinstance(model, str) else None
    model = as_model(model)
    logs = _log_list("logs", logs)
    if not logs:
        raise InvalidInputError("expected at least one free-motion log, got none")
    if finite_number("regularization", regularization, "[N·m²]") < 0.0:
        raise InvalidInputError(f"expected regularization >= 0 [N·m²], got {regularization!r}")
    if velocity_scale is not None and finite_number("velocity_scale", velocity_scale) <= 0.0:
        raise InvalidInputError(
            "expected velocity_scale > 0 [rad/s] (v_s of the Coulomb term's tanh(q̇/v_s)), or"
            f" None to choose it from the logs, got {velocity_scale!r}"
        )
    try:
        return _identify(model, robot, logs, friction, armature, inertia, validate,
                         velocity_scale, cutoff, regularization, stride, drive_gains)  # fmt: skip
    except np.linalg.LinAlgError:
        if regularization > 0.0:
            raise
        raise InvalidInputError(
            "regularization = 0: the logs leave some parameters undetermined (a singular"
            " normal matrix); expected regularization > 0 [N·m²], e.g. the default 1e-6, which"
            " pulls what the logs cannot see toward the nominal model"
        ) from None


def _log_list(name: str, logs: object) -> list[JointLog]:
    """``logs`` (one JointLog or an iterable of them) as a list, or an error naming ``name``."""
    if isinstance(logs, JointLog):
        return [logs]
    if isinstance(logs, str | bytes) or not isinstance(logs, Iterable):
        raise InvalidInputError(
            f"expected {name} as a JointLog or a list of JointLogs (read_log(path) reads"
            f" one), got {type(logs).__name__}"
        )
    return list(logs)


def _identify(model, robot, logs, friction, armature, inertia, validate, velocity_scale,
              cutoff, regularization, stride, drive_gains) -> Identification:  # fmt: skip
    """``identify`` once its arguments are checked."""
    terms = Terms(inertia, armature, parse_friction(friction), velocity_scale or 0.01)
    if terms.size(model) == 0:
        raise InvalidInputError("expected something to identify: inertia, armature or friction")
    validate = _log_list("validate", validate)
    if drive_gains is not None:
        logs, validate = (
            [_with_gains(log, drive_gains) for log in group] for group in (logs, validate)
        )
    data = model.createData()
    scale, prior = _scales(model, terms), _prior(model, terms)
    arrays = [log_arrays(log, model) for log in logs]
    for log, (_, positions, _, tau) in zip(logs, arrays, strict=True):
        units = warn_torque_units(model, configuration(model, positions), tau, log.source)
        if units is not None and not abs(units[0]) <= REFUSED_RATIO:
            raise IdentificationError(
                f"{units[1]}: not torques in N·m of this robot (another unit, a scaled or"
                " wrong column?); refused: a fit to them would be no model of it"
            )
    source = "given"
    if velocity_scale is None and "coulomb" in terms.friction:
        search = search_velocity_scale(
            model, data, terms, arrays, scale, prior, cutoff, stride, regularization
        )
        terms = replace(terms, velocity_scale=search.velocity_scale)
        source = (
            f"chosen on held-out samples from {search.candidates[0]:g}–"
            f"{search.candidates[-1]:g} rad/s"
        )
    velocity_scale = terms.velocity_scale
    fitting = _equations(model, data, terms, arrays, scale, cutoff, stride)
    R, z = fitting.factor()
    nb = model.njoints - 1 if inertia else 0
    first = 10 * nb
    names = terms.names(model)
    nonnegative = [
        i
        for i, name in enumerate(names)
        if name.split(".")[0] in ("armature", "viscous", "coulomb")
    ]
    theta = solve(R, z, fitting.rows, prior, scale, regularization, nb, np.array(nonnegative))
    found = excitation(R, scale, fitting.rows, regularization)

    groups = {
        g: theta[first + k * model.nv : first + (k + 1) * model.nv]
        for k, g in enumerate((["armature"] if armature else []) + list(terms.friction))
    }
    identified = apply_parameters(model, theta[:first] if inertia else None, groups.get("armature"))
    try:
        check_model(identified, "the identified model", bodies=False)
    except ModelError as exc:
        raise IdentificationError(f"the fit is not a valid model, refused: {exc}") from None
    problems = excitation_problems(
        [a[1] for a in arrays], len(names), len(found.unexcited), tuple(model.names[1:])
    )
    for problem in problems:
        warnings.warn(f"identify: {problem}", ExcitationWarning, stacklevel=2)
    zeros = np.zeros(model.nv)
    friction_model = None
    if terms.friction:
        friction_model = JointFriction(
            coulomb=groups.get("coulomb", zeros),
            viscous=groups.get("viscous", zeros),
            offset=groups.get("offset", zeros),
            velocity_scale=velocity_scale,
        )
    held, held_nominal = None, None
    if validate:
        held_arrays = [log_arrays(log, model) for log in validate]
        checking = _equations(model, data, terms, held_arrays, scale, cutoff, stride)
        held, held_nominal = _floats(checking.rms(theta)), _floats(checking.rms(prior))
    report = IdentificationReport(
        joint_names=tuple(model.names[1:]),
        rms_fit=_floats(fitting.rms(theta)),
        rms_fit_nominal=_floats(fitting.rms(prior)),
        rms_validate=held,
        rms_validate_nominal=held_nominal,
        condition_number=found.condition_number,
        rank=found.rank,
        parameters=len(names),
        base_parameters=tuple(names[i] for i in found.base),
        unexcited=tuple(names[i] for i in found.unexcited),
        samples=fitting.samples,
        filter=f"Butterworth order 4, {cutoff:g} Hz, zero-phase, on W and tau (parallel)",
        velocity_scale=float(velocity_scale),
        regularization=float(regularization),
        velocity_scale_source=source,
        warnings=problems,
    )
    return Identification(
        identified, friction_model, report, names, theta, robot, drive_gains=drive_gains
    )


def _with_gains(log: object, gains: DriveGains) -> object:
    """The log with torques from its currents (logs without currents, or not logs, as they
    are: ``log_arrays`` checks them)."""
    if isinstance(log, JointLog) and log.current is not None:
        return log.with_drive_gains(gains)
    return log
