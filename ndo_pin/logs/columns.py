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
``label``               per-sample label (optional)                 text
======================  ==========================================  =========

The joints are the ``q_`` columns, in file order. Other layouts take a map from these
names to the file's: ``columns={"t": "stamp", "q_joint1": "pos0", "tau_joint1": "eff0"}``;
file columns that are neither mapped nor named by default are ignored.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from ndo_pin.errors import LogError

__all__ = ["PREFIXES", "canonical_header", "log_columns", "resolve"]

PREFIXES = ("q", "dq", "tau", "f_ext", "f_dis")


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
    if not columns:
        return header
    absent = [f"{ours}: {theirs}" for ours, theirs in columns.items() if theirs not in header]
    if absent:
        raise LogError(f"{path}: the column map names columns the file lacks: {absent}")
    inverse = {theirs: ours for ours, theirs in columns.items()}
    return [inverse.get(name, name if name not in columns else None) for name in header]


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
        joint_names = [name[2:] for name in names if name and name.startswith("q_")]
    joints = tuple(joint_names)
    if not joints:
        raise LogError(f"{path}: expected position columns 'q_<joint>', got {list(names)}")
    fields: dict[str, list[int] | int | None] = {"t": position["t"]}
    for prefix in PREFIXES:
        wanted = [f"{prefix}_{joint}" for joint in joints]
        found = [position.get(name) for name in wanted]
        missing = [name for name, i in zip(wanted, found, strict=True) if i is None]
        if prefix in ("q", "tau") and missing:
            raise LogError(f"{path}: missing columns {missing}")
        if missing and len(missing) < len(wanted):
            raise LogError(f"{path}: expected {prefix} for every joint or none, missing {missing}")
        fields[prefix] = None if missing else found
    fields["label"] = position.get("label")
    return joints, fields
