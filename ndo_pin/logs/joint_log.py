"""A robot's joint log: time stamps, positions, velocities, torques or motor currents, optional
ground truth."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from ndo_pin.errors import LogError
from ndo_pin.logs.cleaning import CleaningReport
from ndo_pin.logs.fields import (
    PER_JOINT,
    checked_labels,
    checked_matrix,
    checked_names,
    checked_stamps,
    checked_start,
    cleaned_fields,
)
from ndo_pin.logs.files import LogFiles
from ndo_pin.logs.model_order import column_order, model_joint_names
from ndo_pin.logs.plausibility import warn_implausible
from ndo_pin.logs.stamps import fields_from_stamps
from ndo_pin.logs.transforms import LogTransforms
from ndo_pin.models.source import as_model

__all__ = ["JointLog"]


@dataclass(frozen=True, eq=False)
class JointLog(LogFiles, LogTransforms):
    """N samples of n joints, in the order of ``joint_names``; arrays are read-only.

    Sample k is the state measured at t[k] and the torque commanded (or measured) at t[k],
    held until t[k+1]: ``ndo_pin.estimate`` feeds the observer (q[k], dq[k]) with tau[k−1]
    over dt = t[k] − t[k−1]. Build one with :meth:`from_arrays` or a reader
    (``read_csv``, ``read_parquet``, ``read_bag``); the constructor only checks.

    Attributes:
        t: time stamps [s], (N,), strictly increasing, per-sample dt (no resampling).
        q: joint positions [rad or m], (N, n): one per joint (Pinocchio's q when nq == nv;
            ``ndo_pin.logs.configuration`` converts for continuous joints).
        dq: joint velocities [rad/s], (N, n), or ``None`` when the log has none
            (:meth:`with_velocity_from_positions` makes them).
        tau: joint torques [N·m], (N, n), or ``None`` for a log of motor currents only
            (:meth:`with_drive_gains` makes them; the estimators refuse a log without).
        joint_names: the n joint names, unique.
        f_ext: optional true external joint torque J_fᵀ w [N·m], (N, n) (simulated logs).
        f_dis: optional true disturbance of eq. (3) as the nominal model sees it [N·m], (N, n).
        labels: optional per-sample label (e.g. ``"free"``, ``"payload"``), (N,) str.
        start_ns: the absolute time of t = 0 [ns] (a bag's first stamp; 0 if unknown).
        source: where the log came from (a file name or ``"arrays"``), for messages.
        cleaning: what was dropped on the way in (``CleaningReport``).
        current: optional motor currents [A], (N, n), as an arm that measures current (UR,
            xArm) logs them: τ = k ∘ (i − i₀) with its drive gains (``DriveGains``).
    """

    t: np.ndarray
    q: np.ndarray
    dq: np.ndarray | None
    tau: np.ndarray
    joint_names: tuple[str, ...]
    f_ext: np.ndarray | None = None
    f_dis: np.ndarray | None = None
    labels: np.ndarray | None = None
    start_ns: int = 0
    source: str = "arrays"
    cleaning: CleaningReport = field(default_factory=CleaningReport)
    current: np.ndarray | None = None

    def __post_init__(self) -> None:
        names = checked_names(self.joint_names, None, self.source)
        if len(set(names)) != len(names) or not names:
            raise LogError(f"{self.source}: expected unique joint names, got {list(names)}")
        t = checked_stamps(self.t, self.source)
        n = len(names)
        if not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0.0):
            raise LogError(f"{self.source}: expected finite, strictly increasing time stamps")
        arrays: dict[str, Any] = {"t": t, "joint_names": names}
        for name in PER_JOINT:
            value = getattr(self, name)
            if value is None:
                if name == "q" or (name == "tau" and self.current is None):
                    raise LogError(f"{self.source}: expected {name}, got None")
                continue
            array = checked_matrix(name, value, len(t), n)
            bad = np.argwhere(~np.isfinite(array))
            if bad.size:
                row, col = bad[0]
                raise LogError(
                    f"{self.source}: expected finite {name}, got {array[row, col]} at row {row},"
                    f" joint {names[col]!r}"
                )
            arrays[name] = array
        if self.labels is not None:
            arrays["labels"] = checked_labels(self.labels, len(t), self.source)
        start_ns = checked_start(self.start_ns, self.source)
        ends = [round(float(x) * 1e9) for x in (t[0], t[-1])]
        ends += [start_ns + end for end in ends]
        if not all(-(2**63) <= end < 2**63 for end in ends):  # stamps_ns would overflow
            raise LogError(
                f"{self.source}: expected start_ns + t·1e9 within int64 [ns], got start_ns"
                f" {start_ns} and t from {float(t[0])!r} to {float(t[-1])!r} s"
            )
        arrays["start_ns"] = start_ns
        for name, value in arrays.items():
            if isinstance(value, np.ndarray):
                value.flags.writeable = False
            object.__setattr__(self, name, value)

    # -- constructors ------------------------------------------------------------------
    @classmethod
    def from_arrays(
        cls,
        t: ArrayLike,
        q: ArrayLike,
        tau: ArrayLike | None = None,
        dq: ArrayLike | None = None,
        joint_names: Sequence[str] | None = None,
        *,
        current: ArrayLike | None = None,
        f_ext: ArrayLike | None = None,
        f_dis: ArrayLike | None = None,
        labels: ArrayLike | None = None,
        start_ns: int = 0,
        clean: bool = True,
        source: str = "arrays",
        malformed: int = 0,
    ) -> JointLog:
        """A log from arrays, with its bad rows dropped (``clean``) or refused.

        Args:
            t: time stamps [s], (N,).
            q: positions, (N, n) (or (N,) for one joint).
            tau: torques [N·m], (N, n); may be omitted when ``current`` is given.
            dq: velocities [rad/s], (N, n), or ``None``.
            joint_names: n names; ``joint_1`` … ``joint_n`` if omitted.
            current: motor currents [A], (N, n), beside or instead of ``tau``.
            f_ext: optional ground truth (see the class attributes).
            f_dis: optional ground truth (see the class attributes).
            labels: optional ground truth (see the class attributes).
            start_ns: the absolute time of t = 0 [ns].
            clean: drop rows with NaN, absurd or non-increasing stamps and repeats, counted
                in ``cleaning`` and announced by a ``LogCleaningWarning``
                (``ndo_pin.logs.cleaning``); ``False`` refuses them instead.
            source: a name for messages (the file the arrays came from).
            malformed: rows a reader could not parse, to add to the report.

        Raises:
            LogError: inconsistent shapes, names that do not match the columns, no usable row,
                neither tau nor current, or (``clean=False``) a row that breaks a rule.
        """
        fields, _ = cleaned_fields(
            t, q, tau, dq, joint_names, f_ext=f_ext, f_dis=f_dis, labels=labels,
            start_ns=start_ns, clean=clean, source=source, malformed=malformed, current=current,
        )  # fmt: skip
        return cls(**fields)

    @classmethod
    def from_stamps(
        cls, stamps_ns: ArrayLike, q: ArrayLike, tau: ArrayLike | None = None, **kwargs: object
    ) -> JointLog:
        """As :meth:`from_arrays`, from integer time stamps [ns] (ROS, bags).

        The stamps stay integers until the first kept one is subtracted: t = (t_ns − t0_ns)/1e9
        and ``start_ns`` = t0_ns. (A stamp near 1.7e9 s held as float64 seconds has a
        resolution of only 0.24 µs.)

        Args:
            stamps_ns: integer stamps [ns], (N,).
            q: as :meth:`from_arrays`.
            tau: as :meth:`from_arrays`.
            **kwargs: as :meth:`from_arrays` (not ``t`` nor ``start_ns``).
        """
        return cls(**fields_from_stamps(stamps_ns, q, tau, **kwargs))

    @property
    def stamps_ns(self) -> np.ndarray:
        """The absolute stamps start_ns + round(t·1e9) [ns], (N,) int64."""
        return np.int64(self.start_ns) + np.rint(self.t * 1e9).astype(np.int64)

    # -- views -------------------------------------------------------------------------
    def __len__(self) -> int:
        return len(self.t)

    @property
    def n(self) -> int:
        """Number of joints."""
        return len(self.joint_names)

    @property
    def dt(self) -> np.ndarray:
        """Per-sample intervals t[k] − t[k−1], [s], (N − 1,)."""
        return np.diff(self.t)

    @property
    def duration(self) -> float:
        """t[−1] − t[0], [s]."""
        return float(self.t[-1] - self.t[0])

    def rows(self, start: int | None = None, stop: int | None = None) -> JointLog:
        """The samples start … stop − 1 (Python slice rules), same joints and report."""
        window = slice(start, stop)
        changes = {
            name: getattr(self, name)[window]
            for name in ("t", *PER_JOINT, "labels")
            if getattr(self, name) is not None
        }
        return replace(self, **changes)

    def for_model(self, model: pin.Model | str, drop_extra: bool = False) -> JointLog:
        """The log with its joints in the model's velocity order and names.

        Args:
            model: the Pinocchio model (1-DOF joints; locked joints are simply absent), or
                anything ``ndo_pin.load_model`` accepts.
            drop_extra: ignore the log's joints the model does not have (e.g. the fingers
                of a Panda whose model locks them) instead of refusing them.

        Raises:
            LogError: the model has joints the log lacks, or the log has extra joints and
                not ``drop_extra``; the message lists the missing and the extra names.
        """
        model = as_model(model)
        wanted = model_joint_names(model)
        order = column_order(self.joint_names, wanted, drop_extra, self.source)
        warn_implausible(self.t, self.q[:, order], model, self.source)  # degrees? ms?
        if tuple(order) == tuple(range(self.n)):
            return self
        changes = {
            name: getattr(self, name)[:, order]
            for name in PER_JOINT
            if getattr(self, name) is not None
        }
        return replace(self, joint_names=wanted, **changes)
