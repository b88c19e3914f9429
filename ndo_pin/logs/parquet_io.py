"""Parquet joint logs (pyarrow): the CSV's default column names, float64 columns, exact.

The table's metadata keeps ``start_ns`` and the joint order (``ndo_pin.start_ns``,
``ndo_pin.joint_names``); files from elsewhere need only the columns (or a column map).
Null values read as NaN, so those rows are dropped and counted like any non-finite row.
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping, Sequence

import numpy as np

from ndo_pin.errors import LogError, LogNotFoundError
from ndo_pin.logs.columns import PREFIXES, canonical_header, log_columns, resolve
from ndo_pin.logs.joint_log import JointLog
from ndo_pin.logs.tabular import log_from_blocks

__all__ = ["read_parquet", "write_parquet"]


def write_parquet(log: JointLog, path: str | os.PathLike) -> None:
    """Write the log with the default column names, float64 (labels as strings)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    table = pa.table({name: pa.array(values) for name, values in log_columns(log).items()})
    metadata = {
        "ndo_pin.start_ns": str(int(log.start_ns)),
        "ndo_pin.joint_names": json.dumps(list(log.joint_names)),
    }
    pq.write_table(table.replace_schema_metadata(metadata), path)


def read_parquet(
    path: str | os.PathLike,
    columns: Mapping[str, str] | None = None,
    *,
    joint_names: Sequence[str] | None = None,
    time_unit: str = "s",
    clean: bool = True,
) -> JointLog:
    """A log from a Parquet file; the arguments are those of ``read_csv``.

    Raises:
        LogNotFoundError: no such file.
        LogError: not a Parquet file, missing or duplicate columns, non-numeric columns, no
            usable row, or (``clean=False``) a bad row.
    """
    import pyarrow as pa
    import pyarrow.parquet as pq

    if time_unit not in ("s", "ns"):
        raise LogError(f"expected time_unit 's' or 'ns', got {time_unit!r}")
    if not os.path.isfile(path):
        raise LogNotFoundError(f"{path}: no such log file")
    try:
        table = pq.read_table(path)
    except (pa.ArrowInvalid, OSError) as error:
        raise LogError(f"{path}: not a readable Parquet file ({error})") from None
    metadata = {k.decode(): v.decode() for k, v in (table.schema.metadata or {}).items()}
    header = canonical_header(table.column_names, columns, path)
    if joint_names is None and not columns and "ndo_pin.joint_names" in metadata:
        joint_names = json.loads(metadata["ndo_pin.joint_names"])
    joints, index = resolve(header, path, joint_names)

    def column(i: int, kind=float) -> np.ndarray:
        try:
            return table.column(i).to_numpy(zero_copy_only=False).astype(kind)
        except (TypeError, ValueError, pa.ArrowInvalid):
            name = table.column_names[i]
            raise LogError(f"{path}: column {name!r}: expected numbers") from None

    blocks = {
        prefix: np.column_stack([column(i) for i in index[prefix]])
        for prefix in PREFIXES
        if index[prefix]
    }
    labels = None if index["label"] is None else column(index["label"], str)
    ns = time_unit == "ns"
    return log_from_blocks(
        column(index["t"], np.int64) if ns else column(index["t"]),
        blocks,
        time_unit=time_unit,
        start_ns=0 if ns else int(metadata.get("ndo_pin.start_ns", 0)),
        joints=joints,
        labels=labels,
        clean=clean,
        source=str(path),
    )
