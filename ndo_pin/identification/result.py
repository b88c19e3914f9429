"""What ``identify`` returns, and its plain-JSON file (``save`` / ``load``).

The file holds, per moving body (named by the joint that carries it), the mass [kg], the
centre of mass in the joint frame [m], the rotational inertia about the centre of mass in
joint-frame axes [kg·m²] and the ten dynamic parameters; the armature per joint [kg·m²];
the friction (``JointFriction.to_dict``); and the report. The kinematics are not in it:
``load`` applies the file to the nominal model it names (or the one passed), after checking
that the joint names match.
"""

from __future__ import annotations

import json
import os
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from ndo_pin.errors import InvalidInputError
from ndo_pin.friction import JointFriction
from ndo_pin.identification.stored import read_contents
from ndo_pin.logs.drive_gains import DriveGains
from ndo_pin.models.source import as_model

__all__ = ["FORMAT", "Identification", "IdentificationReport", "apply_parameters"]

FORMAT = "ndo_pin.identification/1"


@dataclass(frozen=True)
class IdentificationReport:
    """How well the identified model explains the torques, and what the data could not tell.

    RMS errors are per joint [N·m], (nv,), between the filtered motor torque and the model's
    prediction on the same filtered samples; "nominal" is the input model with its own
    armature and no friction. ``validate`` fields are None without held-out logs.

    Attributes:
        joint_names: the model's joints, (nv,).
        rms_fit: identified model on the fitting logs.
        rms_fit_nominal: nominal model on the fitting logs.
        rms_validate: identified model on the held-out logs, or None.
        rms_validate_nominal: nominal model on the held-out logs, or None.
        condition_number: σ_max/σ_min of the scaled base-parameter regressor [1].
        rank: number of base parameters.
        parameters: number of parameters p.
        base_parameters: names of a set of base parameters (``excitation``).
        unexcited: names of the parameters the data did not fix (kept near the URDF).
        samples: samples used from the fitting logs (after trimming and decimation).
        filter: the velocity/torque filter, e.g. "Butterworth order 4, 10 Hz, zero-phase".
        velocity_scale: v_s of the Coulomb term tanh(q̇/v_s) [rad/s].
        regularization: ρ of the fit [N·m²].
        velocity_scale_source: "given", or how it was chosen from the data.
        warnings: what the logs did not excite (``ExcitationWarning``); empty when the
            fit is supported by the data.
    """

    joint_names: tuple[str, ...]
    rms_fit: tuple[float, ...]
    rms_fit_nominal: tuple[float, ...]
    rms_validate: tuple[float, ...] | None
    rms_validate_nominal: tuple[float, ...] | None
    condition_number: float
    rank: int
    parameters: int
    base_parameters: tuple[str, ...]
    unexcited: tuple[str, ...]
    samples: int
    filter: str
    velocity_scale: float
    regularization: float
    velocity_scale_source: str = "given"
    warnings: tuple[str, ...] = ()

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> IdentificationReport:
        """The inverse of ``dataclasses.asdict`` (lists back to tuples)."""
        fields = {k: tuple(v) if isinstance(v, list) else v for k, v in data.items()}
        return cls(**fields)


def apply_parameters(model: pin.Model, theta: np.ndarray, armature: np.ndarray | None) -> pin.Model:
    """A copy of ``model`` with body inertias from θ (10 per body) and optional armature."""
    identified = pin.Model(model)
    if theta is not None:
        for i in range(1, model.njoints):
            block = np.asarray(theta[10 * (i - 1) : 10 * i], dtype=float)
            identified.inertias[i] = pin.Inertia.FromDynamicParameters(block)
    if armature is not None:
        identified.armature = np.asarray(armature, dtype=float).copy()
    return identified


@dataclass(frozen=True, eq=False)
class Identification:
    """An identified robot.

    Attributes:
        model: a new ``pinocchio.Model`` with the identified inertias and armature (the
            input model is not modified).
        friction: the identified friction, or None if none was identified.
        report: the :class:`IdentificationReport`.
        parameter_names: names of the identified parameters, (p,).
        parameters: their values θ (units per name: kg, kg·m, kg·m², N·m·s/rad, N·m), (p,).
        robot: the model's source when it was given by name or path, else None.
        drive_gains: the drive gains the logs' currents were turned into torques with
            (``DriveGains``), or None for logs of torques; saved with the file.
    """

    model: pin.Model
    friction: JointFriction | None
    report: IdentificationReport
    parameter_names: tuple[str, ...]
    parameters: np.ndarray
    robot: str | None = None
    drive_gains: DriveGains | None = None

    def __post_init__(self) -> None:
        self.parameters.flags.writeable = False

    def to_dict(self) -> dict[str, Any]:
        """Everything as plain lists, numbers and strings."""
        bodies = []
        for i in range(1, self.model.njoints):
            inertia = self.model.inertias[i]
            bodies.append(
                {
                    "joint": self.model.names[i],
                    "mass": float(inertia.mass),
                    "com": inertia.lever.tolist(),
                    "inertia_about_com": inertia.inertia.tolist(),
                    "dynamic_parameters": inertia.toDynamicParameters().tolist(),
                }
            )
        return {
            "format": FORMAT,
            "robot": self.robot,
            "joints": list(self.model.names)[1:],
            "bodies": bodies,
            "armature": np.asarray(self.model.armature).tolist(),
            "friction": None if self.friction is None else self.friction.to_dict(),
            "parameters": dict(zip(self.parameter_names, self.parameters.tolist(), strict=True)),
            "report": asdict(self.report),
            **({} if self.drive_gains is None else {"drive_gains": self.drive_gains.to_dict()}),
        }

    def save(self, path: str | os.PathLike) -> None:
        """Write the identification as indented JSON to ``path``."""
        Path(path).write_text(json.dumps(self.to_dict(), indent=2) + "\n", encoding="utf-8")

    @classmethod
    def load(cls, path: str | os.PathLike, model: pin.Model | str | None = None) -> Identification:
        """Read a file written by :meth:`save` and apply it to the nominal model.

        Args:
            path: the JSON file.
            model: the nominal model (or its name/URDF path); ``None`` for the file's "robot".

        Raises:
            ModelNotFoundError: the file does not exist.
            InvalidInputError: not an identification file, joints that do not match, a
                missing key, or values that are not physical (``stored``).
        """
        from ndo_pin.errors import ModelNotFoundError

        path = Path(path)
        if not path.is_file():
            raise ModelNotFoundError(f"expected an identification JSON file, {path} does not exist")
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
        except (UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise InvalidInputError(f"expected JSON in {path}, got: {exc}") from None
        if not isinstance(data, dict) or data.get("format") != FORMAT:
            raise InvalidInputError(f"expected an identification file ({FORMAT!r}) in {path}")
        if model is None and data.get("robot") is None:
            raise InvalidInputError(f"{path} names no robot: pass the nominal model")
        nominal = as_model(data["robot"] if model is None else model)
        stored = read_contents(path, data, list(nominal.names)[1:])
        try:
            report = IdentificationReport.from_dict(stored.report)
        except TypeError as exc:
            raise InvalidInputError(f"{path}: 'report': {exc}") from None
        identified = apply_parameters(nominal, stored.theta, stored.armature)
        gains = None
        if data.get("drive_gains") is not None:
            gains = DriveGains.from_dict(data["drive_gains"], f"{path}: 'drive_gains'")
        return cls(
            identified,
            stored.friction,
            report,
            stored.names,
            stored.values,
            data.get("robot"),
            drive_gains=gains,
        )
