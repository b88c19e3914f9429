"""Drive gains: the torque a current-driven arm's joints make per ampere, τ = k ∘ (i − i₀).

An arm that measures motor currents and not joint torques (a UR, an xArm) logs i [A] per
joint; its torque through the gear is τ = k ∘ (i − i₀) with k the torque constant times
the gear ratio [N·m/A] and i₀ a current offset [A]. Makers state k nominally, and the
actual value differs from arm to arm and joint to joint by several percent, which scales
every torque-based number (a payload, a contact force, a threshold in N·m) by the same
error. ``ndo_pin.calibrate_drive_gains`` fits k from one run carrying a known load
(docs/current.md); :class:`DriveGains` holds the result, with its standard errors, and
turns a log's currents into torques (``JointLog.with_drive_gains``).

A gains file is JSON: ``{"format": "ndo_pin drive gains v1", "joints": [...], "k": [...],
"offset": [...], "k_std": [...], "offset_std": [...], "calibrated": [...], ...}``, unknown
standard errors as ``null``; an identification file keeps the same mapping under its key
``drive_gains``.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ndo_pin.errors import InvalidInputError, LogError

__all__ = ["FORMAT", "DriveGains", "read_drive_gains", "require_torques"]

FORMAT = "ndo_pin drive gains v1"


def _vector(name: str, value: Any, n: int, *, nan: bool = False) -> np.ndarray:
    try:
        array = np.array([np.nan if v is None else v for v in np.ravel(value)], dtype=float)
    except (TypeError, ValueError):
        array = None
    if array is None or array.shape != (n,) or (not nan and not np.all(np.isfinite(array))):
        raise InvalidInputError(
            f"expected {name} as {n} {'numbers' if nan else 'finite numbers'} (one per joint),"
            f" got {str(value)[:80]}"
        )
    if nan and np.any(np.isinf(array)):
        raise InvalidInputError(f"expected {name} finite or unknown (NaN), got {array.tolist()}")
    return array


@dataclass(frozen=True, eq=False)
class DriveGains:
    """Per-joint drive gains of a current-driven arm; arrays are read-only.

    Attributes:
        joint_names: the n joints, in the order of the arrays.
        k: torque per ampere through the gear [N·m/A], (n,), > 0.
        offset: current offset i₀ [A], (n,) (zeros when unknown): τ = k ∘ (i − i₀).
        k_std: standard error of k [N·m/A], (n,); NaN where k was given, not estimated.
        offset_std: standard error of i₀ [A], (n,); NaN where not estimated.
        calibrated: per joint, whether k was fitted from data (``calibrate_drive_gains``)
            or kept at the nominal value, (n,) bool.
        nominal: the nominal k the calibration started from [N·m/A], (n,), or None.
        load_mass: the known mass the gains were calibrated with [kg], or None.
        load_com: the load's centre of mass in the load frame [m], (3,) (given or estimated
            with the gains), or None.
        load_com_std: its standard error [m], (3,) (zeros when given), or None.
        frame: the frame the calibration load was fixed to, or None.
        source: where the gains came from (a file, ``"calibration"``, ``"nominal"``).
    """

    joint_names: tuple[str, ...]
    k: np.ndarray
    offset: np.ndarray | None = None
    k_std: np.ndarray | None = None
    offset_std: np.ndarray | None = None
    calibrated: tuple[bool, ...] | None = None
    nominal: np.ndarray | None = None
    load_mass: float | None = None
    load_com: np.ndarray | None = None
    load_com_std: np.ndarray | None = None
    frame: str | None = None
    source: str = "nominal"

    def __post_init__(self) -> None:
        names = self.joint_names
        if isinstance(names, str) or not all(isinstance(j, str) for j in names) or not names:
            raise InvalidInputError(f"expected joint_names as a list of strings, got {names!r:.80}")
        names = tuple(names)
        if len(set(names)) != len(names):
            raise InvalidInputError(f"expected unique joint names, got {list(names)}")
        n = len(names)
        k = _vector("k [N·m/A]", self.k, n)
        if np.any(k <= 0.0):
            raise InvalidInputError(f"expected k > 0 [N·m/A] per joint, got {k.tolist()}")
        values: dict[str, Any] = {"joint_names": names, "k": k}
        values["offset"] = np.zeros(n) if self.offset is None else _vector(
            "offset [A]", self.offset, n
        )  # fmt: skip
        for name in ("k_std", "offset_std"):
            given = getattr(self, name)
            values[name] = (
                np.full(n, np.nan) if given is None else _vector(name, given, n, nan=True)
            )
        calibrated = (False,) * n if self.calibrated is None else tuple(self.calibrated)
        if len(calibrated) != n or not all(isinstance(c, bool | np.bool_) for c in calibrated):
            raise InvalidInputError(f"expected calibrated as {n} booleans, got {calibrated!r:.80}")
        values["calibrated"] = tuple(bool(c) for c in calibrated)
        if self.nominal is not None:
            values["nominal"] = _vector("nominal [N·m/A]", self.nominal, n)
        for name in ("load_com", "load_com_std"):
            if getattr(self, name) is not None:
                values[name] = _vector(name, getattr(self, name), 3)
        if self.load_mass is not None:
            mass = float(self.load_mass)
            if not (math.isfinite(mass) and mass > 0.0):
                raise InvalidInputError(f"expected load_mass > 0 [kg], got {self.load_mass!r}")
            values["load_mass"] = mass
        for name, value in values.items():
            if isinstance(value, np.ndarray):
                value.flags.writeable = False
            object.__setattr__(self, name, value)

    @property
    def n(self) -> int:
        """Number of joints."""
        return len(self.joint_names)

    @property
    def nominal_joints(self) -> tuple[str, ...]:
        """The joints whose k was not fitted (kept at the nominal value)."""
        return tuple(j for j, c in zip(self.joint_names, self.calibrated, strict=True) if not c)

    @classmethod
    def from_nominal(
        cls, joint_names: Sequence[str], k: ArrayLike, offset: ArrayLike | None = None
    ) -> DriveGains:
        """The maker's stated gains: k [N·m/A] (a float or (n,)), optional i₀ [A] (n,)."""
        names = tuple(joint_names)
        k = np.broadcast_to(np.asarray(k, dtype=float), (len(names),)).copy()
        return cls(names, k, offset, nominal=k, source="nominal")

    def for_joints(self, joint_names: Sequence[str], source: str = "log") -> DriveGains:
        """The gains in the order of ``joint_names`` (each must have a gain).

        Raises:
            LogError: a joint without a gain; the message lists the missing names.
        """
        names = tuple(joint_names)
        index = {name: i for i, name in enumerate(self.joint_names)}
        missing = [j for j in names if j not in index]
        if missing:
            raise LogError(
                f"{source}: expected drive gains for every joint, the gains ({self.source}) lack"
                f" {missing}; they have {list(self.joint_names)}"
            )
        if names == self.joint_names:
            return self
        order = [index[j] for j in names]
        pick = {
            name: None if getattr(self, name) is None else getattr(self, name)[order]
            for name in ("k", "offset", "k_std", "offset_std", "nominal")
        }
        return DriveGains(
            names,
            calibrated=tuple(self.calibrated[i] for i in order),
            load_mass=self.load_mass,
            load_com=self.load_com,
            load_com_std=self.load_com_std,
            frame=self.frame,
            source=self.source,
            **pick,
        )

    def torque(self, current: ArrayLike) -> np.ndarray:
        """τ = k ∘ (i − i₀) [N·m], (N, n), for currents i [A], (N, n) in this order."""
        return self.k * (np.asarray(current, dtype=float) - self.offset)

    # -- files ---------------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        """Plain lists, numbers and strings; unknown standard errors as None."""

        def listed(value):
            if value is None:
                return None
            return [None if not math.isfinite(x) else float(x) for x in value]

        return {
            "format": FORMAT,
            "joints": list(self.joint_names),
            "k": listed(self.k),
            "offset": listed(self.offset),
            "k_std": listed(self.k_std),
            "offset_std": listed(self.offset_std),
            "calibrated": list(self.calibrated),
            "nominal": listed(self.nominal),
            "load_mass": self.load_mass,
            "load_com": listed(self.load_com),
            "load_com_std": listed(self.load_com_std),
            "frame": self.frame,
        }

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], source: str = "dict") -> DriveGains:
        """The gains of a :meth:`to_dict` mapping.

        Raises:
            InvalidInputError: not a gains mapping, a missing key, values of the wrong count
                or not finite; the message names ``source`` and the key.
        """
        if not isinstance(data, Mapping) or data.get("format") != FORMAT:
            raise InvalidInputError(
                f"{source}: expected drive gains ({FORMAT!r}), got no such format"
            )
        missing = [key for key in ("joints", "k") if key not in data]
        if missing:
            raise InvalidInputError(
                f"{source}: expected the keys 'joints' and 'k', missing {missing}"
            )
        keys = ("offset", "k_std", "offset_std", "calibrated", "nominal", "load_mass")
        keys += ("load_com", "load_com_std", "frame")
        try:
            return cls(
                tuple(data["joints"]),
                data["k"],
                source=source,
                **{key: data.get(key) for key in keys},
            )
        except (InvalidInputError, TypeError) as exc:
            raise InvalidInputError(f"{source}: {exc}") from None

    def save(self, path: str | os.PathLike) -> None:
        """Write the gains as indented JSON."""
        Path(path).write_text(json.dumps(self.to_dict(), indent=2) + "\n", encoding="utf-8")

    @classmethod
    def load(cls, path: str | os.PathLike) -> DriveGains:
        """Gains from a gains JSON (:meth:`save`) or an identification file that holds them.

        Raises:
            InvalidInputError: no such file, not JSON, or neither kind of file.
        """
        return read_drive_gains(path)


def read_drive_gains(path: str | os.PathLike) -> DriveGains:
    """``DriveGains.load``: a gains JSON, or the ``drive_gains`` of an identification file."""
    path = Path(path)
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InvalidInputError(
            f"expected a drive gains JSON file, {path} does not exist"
        ) from None
    except IsADirectoryError:
        raise InvalidInputError(f"expected a drive gains JSON file, {path} is a folder") from None
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise InvalidInputError(f"expected JSON in {path}, got: {exc}") from None
    if isinstance(data, dict) and data.get("format") != FORMAT and "drive_gains" in data:
        if data["drive_gains"] is None:
            raise InvalidInputError(f"{path}: the identification file holds no drive gains")
        data = data["drive_gains"]
    return DriveGains.from_dict(data, source=str(path))


def require_torques(log: Any, what: str) -> None:
    """Nothing if the log has joint torques; else a LogError saying what to do.

    Args:
        log: a ``JointLog``.
        what: the operation that needs them (``"estimate"``, ``"identify"``), for the message.
    """
    if log.tau is None:
        raise LogError(
            f"{log.source}: {what} needs joint torques [N·m], the log has motor currents [A]"
            " only: convert them with its drive gains first, log.with_drive_gains(gains)"
            " (ndo_pin.DriveGains; calibrated with ndo_pin.calibrate_drive_gains), or"
            " --drive-gains FILE on the command line"
        )
