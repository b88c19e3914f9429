"""UR recordings as ur_rtde writes them: ``RTDEReceiveInterface.startFileRecording``'s CSV.

ur_rtde records the RTDE output fields it receives as CSV, one column per value with its
own header: ``timestamp`` (the controller's time [s]) and, for each six-vector field, the
field's name with the joint index, ``actual_q_0`` … ``actual_q_5``; with the default
variable list also ``target_q_*``, ``target_qd_*``, ``target_current_*``,
``target_moment_*``, ``actual_current_*``, ``joint_temperatures_*``, ``robot_mode``,
``safety_mode`` and the rest. A file whose header has ``timestamp`` and ``actual_q_0`` (and
no ``t``) is read as such by ``read_csv``/``read_log``, through the column map of
:func:`rtde_columns`:

==========================  ==================  ======  =======================================
RTDE column                 log field           unit    why
==========================  ==================  ======  =======================================
``timestamp``               ``t``               s       the controller's clock, per sample
``actual_q_<i>``            ``q_<joint i>``     rad     measured (encoders)
``actual_qd_<i>``           ``dq_<joint i>``    rad/s   measured (if recorded)
``actual_current_<i>``      ``current_<j i>``   A       measured motor current
==========================  ==================  ======  =======================================

Joint i is the i-th of ``UR_JOINTS`` (the names of UR's URDFs), or of the ``joint_names``
given. ``target_moment`` is not read: it is the controller's own torque command, computed
from its model of the arm and the payload it was told, not a measurement of what the joints
do, so a residual built on it would see neither a load nor a contact the controller does
not know. ``actual_current`` is measured; τ = k ∘ (i − i₀) with the drive gains
(``DriveGains``) makes the torques.
"""

from __future__ import annotations

import csv
import os
from collections.abc import Mapping, Sequence

import numpy as np
from numpy.typing import ArrayLike

from ndo_pin.errors import LogError
from ndo_pin.logs.paths import atomic_output

__all__ = ["UR_JOINTS", "is_rtde_header", "read_rtde_csv", "rtde_columns", "write_rtde_csv"]

UR_JOINTS = (
    "shoulder_pan_joint",
    "shoulder_lift_joint",
    "elbow_joint",
    "wrist_1_joint",
    "wrist_2_joint",
    "wrist_3_joint",
)
"""The six joints of a UR arm, in RTDE's index order (base to tool)."""

_READ = (("q", "actual_q"), ("dq", "actual_qd"), ("current", "actual_current"))


def is_rtde_header(header: Sequence[str]) -> bool:
    """Whether a CSV header is ur_rtde's (``timestamp`` and ``actual_q_0``, no ``t``)."""
    names = {str(name).strip() for name in header}
    return "timestamp" in names and "actual_q_0" in names and "t" not in names


def rtde_columns(
    header: Sequence[str], joint_names: Sequence[str] | None = None, source: str = "rtde"
) -> dict[str, str]:
    """The column map (default name -> RTDE column) of a ur_rtde recording.

    Args:
        header: the file's column names.
        joint_names: the names of joints 0, 1, … (default ``UR_JOINTS``).
        source: the file, for messages.

    Raises:
        LogError: no ``timestamp`` or ``actual_q_*`` columns, or joint names that do not
            match the count of ``actual_q_*`` columns.
    """
    names = {str(name).strip() for name in header}
    count = 0
    while f"actual_q_{count}" in names:
        count += 1
    if "timestamp" not in names or not count:
        raise LogError(
            f"{source}: expected a ur_rtde recording with columns 'timestamp' and"
            f" 'actual_q_0'…, got {sorted(names)[:12]}"
        )
    joints = UR_JOINTS[:count] if joint_names is None else tuple(joint_names)
    if len(joints) != count:
        raise LogError(
            f"{source}: expected {count} joint names for actual_q_0…actual_q_{count - 1}, got"
            f" {len(joints)}: {list(joints)}"
        )
    columns = {"t": "timestamp"}
    for ours, theirs in _READ:
        if all(f"{theirs}_{i}" in names for i in range(count)):
            columns.update({f"{ours}_{j}": f"{theirs}_{i}" for i, j in enumerate(joints)})
    if f"current_{joints[0]}" not in columns:
        raise LogError(
            f"{source}: expected the measured motor currents actual_current_0…"
            f"actual_current_{count - 1} (target_moment is the controller's command, not a"
            " measurement), got none"
        )
    return columns


def read_rtde_csv(path, joint_names: Sequence[str] | None = None, clean: bool = True):
    """A ``JointLog`` (q, dq, currents; no torques) of a ur_rtde CSV recording.

    Args:
        path: the CSV file ``startFileRecording`` wrote.
        joint_names: the names of joints 0, 1, … (default ``UR_JOINTS``).
        clean: as ``read_csv``.

    Raises:
        LogError: not such a recording, or what ``read_csv`` raises.
    """
    from ndo_pin.logs.csv_io import read_csv

    return read_csv(path, joint_names=joint_names, clean=clean, rtde=True)


def write_rtde_csv(
    log,
    path: str | os.PathLike,
    *,
    start: float = 0.0,
    target_moment: ArrayLike | None = None,
    target_current: ArrayLike | None = None,
    extra: Mapping[str, ArrayLike] | None = None,
) -> None:
    """Write a current log as ur_rtde records it (simulated recordings for tests and docs).

    Args:
        log: a ``JointLog`` with currents, its joints in RTDE order.
        path: the CSV file.
        start: the controller's clock at t = 0 [s].
        target_moment: the controller's torque command [N·m], (N, n), or None (zeros).
        target_current: the commanded currents [A], (N, n), or None (the actual ones).
        extra: other columns, name -> (N,) values (e.g. ``speed_scaling``).
    """
    if log.current is None:
        raise LogError(f"{log.source}: expected motor currents to write an RTDE recording")
    n, count = log.n, len(log)
    zeros = np.zeros((count, n))
    vectors = {
        "target_q": log.q,
        "target_qd": zeros if log.dq is None else log.dq,
        "target_current": log.current if target_current is None else target_current,
        "target_moment": zeros if target_moment is None else target_moment,
        "actual_q": log.q,
        "actual_qd": zeros if log.dq is None else log.dq,
        "actual_current": log.current,
        "joint_temperatures": np.full((count, n), 30.0),
    }
    scalars = {"robot_mode": np.full(count, 7.0), "safety_mode": np.ones(count)}
    scalars.update({k: np.asarray(v, dtype=float) for k, v in (extra or {}).items()})
    header = ["timestamp"]
    columns = [np.asarray(log.t, dtype=float) + float(start)]
    for name, values in vectors.items():
        values = np.asarray(values, dtype=float).reshape(count, n)
        header += [f"{name}_{i}" for i in range(n)]
        columns += list(values.T)
    header += list(scalars)
    columns += list(scalars.values())
    table = np.column_stack(columns)
    with atomic_output(path) as target, open(target, "w", newline="", encoding="utf-8") as stream:
        writer = csv.writer(stream)
        writer.writerow(header)
        for row in table.tolist():
            writer.writerow([repr(value) for value in row])
