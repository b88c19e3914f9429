"""Parquet joint logs (pyarrow): the CSV's default column names, float64 columns, exact.

The table's metadata keeps ``start_ns`` and the joint order (``ndo_pin.start_ns``,
``ndo_pin.joint_names``); files from elsewhere need only the columns (or a column map).
Null values read as NaN, so those rows are dropped and counted like any non-finite row.
"""

from __future__ import annotations

import json
import os
import re
from collections.abc import Mapping, Sequence

import numpy as np

from ndo_pin.errors import LogError
from ndo_pin.logs.columns import (
    PREFIXES,
    canonical_header,
    check_time_unit,
    log_blocks,
    log_columns,
    resolve,
)
from ndo_pin.logs.digest import content_digest
from ndo_pin.logs.joint_log import JointLog
from ndo_pin.logs.paths import atomic_output, regular_file
from ndo_pin.logs.tabular import log_from_blocks

__all__ = ["read_parquet", "write_parquet"]


def write_parquet(log: JointLog, path: str | os.PathLike) -> None:
    """Write the log with the default column names, float64 (labels as strings); atomically
    (``ndo_pin.logs.paths.atomic_output``)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    table = pa.table({name: pa.array(values) for name, values in log_columns(log).items()})
    digest = content_digest(log.t, log_blocks(log), log.joint_names, log.start_ns, log.labels)
    metadata = {
        "ndo_pin.start_ns": str(int(log.start_ns)),
        "ndo_pin.joint_names": json.dumps(list(log.joint_names)),
        "ndo_pin.sha256": digest,
    }
    with atomic_output(path) as target:
        pq.write_table(table.replace_schema_metadata(metadata), target, write_page_checksum=True)


_KEYS = (b"ndo_pin.start_ns", b"ndo_pin.joint_names", b"ndo_pin.sha256")


def _metadata(raw: Mapping[bytes, bytes] | None, path) -> tuple[int, list[str] | None, str | None]:
    """``start_ns``, the joint names and the digest of ndo_pin's metadata keys (other keys,
    in any encoding, are not ours and are ignored)."""
    ours = {}
    for key, value in (raw or {}).items():
        if key in _KEYS:
            try:
                ours[key.decode()] = value.decode()
            except UnicodeDecodeError:
                raise LogError(f"{path}: metadata {key.decode()!r}: expected UTF-8 text") from None
    text = ours.get("ndo_pin.start_ns", "0")
    if not re.fullmatch(r"-?\d{1,19}", text) or not -(2**63) <= int(text) < 2**63:
        raise LogError(
            f"{path}: metadata 'ndo_pin.start_ns': expected an integer [ns] within int64, got"
            f" {text[:40]!r}"
        )
    names = None
    if "ndo_pin.joint_names" in ours:
        text = ours["ndo_pin.joint_names"]
        try:
            names = json.loads(text)
        except ValueError:  # JSONDecodeError, and numbers too large for Python to print
            names = None
        if not (isinstance(names, list) and names and all(isinstance(n, str) for n in names)):
            raise LogError(
                f"{path}: metadata 'ndo_pin.joint_names': expected a JSON list of strings, got"
                f" {text[:60]!r}"
            )
    digest = ours.get("ndo_pin.sha256")
    return int(ours.get("ndo_pin.start_ns", "0")), names, digest


_SCALE_NS = {"s": 10**9, "ms": 10**6, "us": 10**3, "ns": 1}


def _time_ns(pa, chunked, path, name) -> np.ndarray | None:
    """A timestamp or duration column as exact int64 ns (None for other types)."""
    kind = chunked.type
    if not (pa.types.is_timestamp(kind) or pa.types.is_duration(kind)):
        return None
    counts = chunked.cast(pa.int64()).to_numpy(zero_copy_only=False)
    if counts.dtype.kind != "i":  # nulls come as floats: drop those rows like NaN stamps
        raise LogError(f"{path}: column {name!r}: expected no null time stamps")
    scale = _SCALE_NS[kind.unit]
    limit = (2**63 - 1) // scale
    if counts.size and (counts.max() > limit or counts.min() < -limit):
        raise LogError(f"{path}: column {name!r}: time stamps beyond int64 ns")
    return counts * np.int64(scale)


def read_parquet(
    path: str | os.PathLike,
    columns: Mapping[str, str] | None = None,
    *,
    joint_names: Sequence[str] | None = None,
    time_unit: str = "s",
    clean: bool = True,
) -> JointLog:
    """A log from a Parquet file; the arguments are those of ``read_csv``.

    A ``timestamp`` or ``duration`` time column (any unit) is read as exact integer ns,
    whatever ``time_unit`` says; with ``time_unit="ns"`` a number column must hold
    integers (float seconds would be truncated).

    Raises:
        LogNotFoundError: no such file.
        LogError: not a regular readable Parquet file, bad ndo_pin metadata, missing or
            duplicate columns, non-numeric columns, no usable row, or (``clean=False``) a
            bad row.
    """
    import pyarrow as pa

    time_unit = check_time_unit(time_unit)
    path = regular_file(path)
    try:
        return _read(pa, path, columns, joint_names, time_unit, clean)
    except pa.ArrowException as error:  # a damaged file fails anywhere in pyarrow
        raise LogError(f"{path}: not a readable Parquet file ({error})"[:400]) from None


def _read(pa, path, columns, joint_names, time_unit, clean) -> JointLog:
    import pyarrow.parquet as pq

    try:
        table = pq.read_table(path, page_checksum_verification=True)
    except OSError as error:
        raise LogError(f"{path}: not a readable Parquet file ({error})"[:400]) from None
    start_ns, stored, digest = _metadata(table.schema.metadata, path)
    header = canonical_header(table.column_names, columns, path)
    if joint_names is not None or columns is not None:
        digest = None  # it covers the whole file's columns: a read of chosen ones is not checked
    elif stored is not None:
        joint_names = stored
    joints, index = resolve(header, path, joint_names)

    def column(i: int) -> np.ndarray:
        chunked, name = table.column(i), table.column_names[i]
        kind = chunked.type
        if not (pa.types.is_integer(kind) or pa.types.is_floating(kind) or pa.types.is_null(kind)):
            raise LogError(f"{path}: column {name!r}: expected numbers, got {kind}")
        return chunked.to_numpy(zero_copy_only=False).astype(float)

    blocks = {
        prefix: np.column_stack([column(i) for i in index[prefix]])
        for prefix in PREFIXES
        if index[prefix]
    }
    labels = None
    if index["label"] is not None:
        chunked = table.column(index["label"])
        if not (pa.types.is_string(chunked.type) or pa.types.is_large_string(chunked.type)):
            raise LogError(f"{path}: column 'label': expected strings, got {chunked.type}")
        labels = np.array(["" if v is None else v for v in chunked.to_pylist()], dtype=str)
    time = table.column(index["t"])
    stamps = _time_ns(pa, time, path, table.column_names[index["t"]])
    if stamps is not None:
        time_unit, start_ns = "ns", 0
    elif time_unit == "ns":
        if not pa.types.is_integer(time.type):
            raise LogError(
                f"{path}: column {table.column_names[index['t']]!r}: expected integer"
                f" nanoseconds (time_unit='ns'), got {time.type}"
            )
        stamps = time.to_numpy(zero_copy_only=False)
    return log_from_blocks(
        stamps if stamps is not None else column(index["t"]),
        blocks,
        time_unit=time_unit,
        start_ns=start_ns if time_unit == "s" else 0,
        joints=joints,
        labels=labels,
        clean=clean,
        source=str(path),
        digest=digest,
    )
