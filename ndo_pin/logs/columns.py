"""Column naming of tabular logs (CSV, Parquet): the default names and an explicit map.

Default naming, one column per joint ``<j>`` (the model's joint name):

======================  ==========================================  =========
column                  meaning                                     unit
======================  ==========================================  =========
``t``                   time stamp (or integer ns: ``time_unit``)   s
``q_<j>``               position                                    rad or m
``dq_<j>``              velocity (optional: all joints or none)     rad/s
``tau_<j>``             torque                                      N·m
``f_ext_<j>``           true external torque (optional, simulated)  N·m
``f_dis_<j>``           true disturbance (optional, simulated)      N·m
``current_<j>``         motor current (beside or instead of tau)    A
``label``               per-sample label (optional)                 text
======================  ==========================================  =========

The joints are the names ``<j>`` that have both a ``q_<j>`` and a ``tau_<j>`` (or a
``current_<j>``) column, in file order: a Franka log's desired positions ``q_d1`` …
``q_d7`` beside ``q_1`` … ``q_7`` are not joints (there is no ``tau_d1``), nor is any other
``q_`` column without a torque;
``joint_names=`` chooses the joints explicitly (then only their columns are read, so extra
joints with partial columns, a gripper without velocities, do not matter). Other layouts
take a map from these names to the file's:
``columns={"t": "stamp", "q_joint1": "pos0", "tau_joint1": "eff0"}``. A map that names any
per-joint column defines the columns: the file's other columns are ignored even when they
look like default names; a map of only ``t`` (or ``label``) renames just those.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from ndo_pin.errors import LogError

__all__ = [
    "PREFIXES",
    "canonical_header",
    "check_time_unit",
    "log_blocks",
    "log_columns",
    "resolve",
]

PREFIXES = ("q", "dq", "tau", "f_ext", "f_dis", "current")
_HINT = "; pass joint_names=[...] to choose the joints, or columns={...} to map the file's names"


def check_time_unit(value: object) -> str:
    """``value`` if it is ``"s"`` or ``"ns"``, else a LogError."""
    if value not in ("s", "ns") or not isinstance(value, str):
        raise LogError(f"expected time_unit 's' or 'ns', got {value!r:.40}")
    return value


def _per_joint(name: str) -> bool:
    return any(name.startswith(f"{prefix}_") for prefix in PREFIXES)


def log_blocks(log) -> dict[str, np.ndarray]:
    """The log's per-joint arrays (N, n) by prefix, those it has."""
    return {p: getattr(log, p) for p in PREFIXES if getattr(log, p) is not None}


def log_columns(log) -> dict[str, np.ndarray]:
    """The log's columns under the default names, in the order written."""
    table = {"t": log.t}
    for prefix in PREFIXES:
        values = getattr(log, prefix)
        if values is not None:
            for i, joint in enumerate(log.joint_names):
                table[f"{prefix}_{joint}"] = values[:, i]
    if log.labels is not None:
        table["label"] = log.labels
    return table


def canonical_header(header: Sequence[str], columns: Mapping[str, str] | None, path) -> list[str]:
    """The file's header renamed to the default names (``None`` where a column is ignored).

    Raises:
        LogError: a mapped file column that the file does not have, or a duplicate name.
    """
    header = [str(name).strip() for name in header]
    if len(set(header)) != len(header):
        duplicates = sorted({name for name in header if header.count(name) > 1})
        raise LogError(f"{path}: duplicate columns {duplicates}")
    if columns is None:
        return header
    if not isinstance(columns, Mapping) or not all(
        isinstance(k, str) and isinstance(v, str) for k, v in columns.items()
    ):
        raise LogError(
            "expected columns as a mapping {default name: file column} of strings, e.g."
            f" {{'t': 'stamp', 'q_joint1': 'pos0'}}, got {columns!r:.80}"
        )
    absent = [f"{ours}: {theirs}" for ours, theirs in columns.items() if theirs not in header]
    if absent:
        raise LogError(f"{path}: the column map names columns the file lacks: {absent}")
    inverse = {theirs: ours for ours, theirs in columns.items()}
    if len(inverse) != len(columns):
        raise LogError(f"{path}: the column map uses a file column twice: {dict(columns)}")
    defining = any(_per_joint(ours) for ours in columns)
    return [
        inverse[name]
        if name in inverse
        else None
        if name in columns or (defining and _per_joint(name))
        else name
        for name in header
    ]


def resolve(
    names: Sequence[str | None], path, joint_names: Sequence[str] | None = None
) -> tuple[tuple[str, ...], dict[str, list[int] | int | None]]:
    """Joint names and the column index of each field (a list per joint, None if absent).

    Raises:
        LogError: no ``t`` column, no joints, or a joint without its q or tau column, or
            velocities for only some joints; the message names the file and the columns.
    """
    position = {name: i for i, name in enumerate(names) if name is not None}
    if "t" not in position:
        raise LogError(f"{path}: expected a time column 't' (or a column map), got {list(names)}")
    if joint_names is None:
        torques = {name[4:] for name in names if name and name.startswith("tau_")}
        torques |= {name[8:] for name in names if name and name.startswith("current_")}
        joint_names = [
            name[2:] for name in names if name and name.startswith("q_") and name[2:] in torques
        ]
    elif isinstance(joint_names, str) or not all(isinstance(j, str) for j in joint_names):
        raise LogError(f"expected joint_names as a list of strings, got {joint_names!r:.80}")
    joints = tuple(joint_names)
    if not joints:
        shown = [name for name in names if name][:20]
        unpaired = [f"tau_{name[2:]}" for name in names if name and name.startswith("q_")]
        if unpaired:
            raise LogError(
                f"{path}: missing columns {unpaired[:20]}: a joint <j> needs both q_<j> and"
                f" tau_<j>; got {shown}{_HINT}"
            )
        raise LogError(
            f"{path}: expected joints as pairs of columns 'q_<joint>' and 'tau_<joint>', got"
            f" {shown}{_HINT}"
        )
    if len(set(joints)) != len(joints):
        raise LogError(f"{path}: expected unique joint_names, got {list(joints)}")
    fields: dict[str, list[int] | int | None] = {"t": position["t"]}
    currents = all(f"current_{joint}" in position for joint in joints)
    for prefix in PREFIXES:
        wanted = [f"{prefix}_{joint}" for joint in joints]
        found = [position.get(name) for name in wanted]
        missing = [name for name, i in zip(wanted, found, strict=True) if i is None]
        required = prefix == "q" or (prefix == "tau" and not currents)
        if required and missing:
            raise LogError(f"{path}: missing columns {missing}{_HINT}")
        if missing and len(missing) < len(wanted):
            raise LogError(
                f"{path}: expected {prefix} for every joint or none, missing {missing}{_HINT}"
            )
        fields[prefix] = None if missing else found
    fields["label"] = position.get("label")
    return joints, fields
