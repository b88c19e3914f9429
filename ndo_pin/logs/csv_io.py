"""CSV joint logs: the default column naming (``ndo_pin.logs.columns``), exact round trips.

Written values are the shortest decimal that reads back to the same float64 (Python's
``repr``), so ``read_csv(write_csv(log))`` returns the log bit for bit. The first line is a
comment ``# ndo_pin JointLog start_ns=<int>`` holding the absolute time of t = 0; other
files may have any ``#`` comments, or none.

Rows that cannot be parsed (a truncated last row, a field that is not a number) are
``malformed``: dropped and counted with the other cleaning rules (``ndo_pin.logs.cleaning``),
or, with ``clean=False``, refused with the file, the line and the column in the message.
"""

from __future__ import annotations

import csv
import math
import os
import re
from collections.abc import Mapping, Sequence

import numpy as np

from ndo_pin.errors import LogError, LogNotFoundError
from ndo_pin.logs.columns import PREFIXES, canonical_header, log_columns, resolve
from ndo_pin.logs.joint_log import JointLog
from ndo_pin.logs.tabular import log_from_blocks

__all__ = ["read_csv", "write_csv"]

_START = re.compile(r"#\s*ndo_pin JointLog start_ns=(-?\d+)")


def write_csv(log: JointLog, path: str | os.PathLike) -> None:
    """Write the log with the default column names (t in seconds), exactly."""
    table = log_columns(log)
    names = list(table)
    with open(path, "w", newline="", encoding="utf-8") as stream:
        stream.write(f"# ndo_pin JointLog start_ns={int(log.start_ns)}\n")
        writer = csv.writer(stream)
        writer.writerow(names)
        numeric = np.column_stack([table[name] for name in names if name != "label"])
        labels = table.get("label")
        for k, row in enumerate(numeric.tolist()):
            fields = [repr(value) for value in row]
            writer.writerow(fields if labels is None else [*fields, labels[k]])


def _lines(path: str | os.PathLike):
    if not os.path.isfile(path):
        raise LogNotFoundError(f"{path}: no such log file")
    with open(path, newline="", encoding="utf-8") as stream:
        try:
            yield from enumerate(stream, start=1)
        except UnicodeDecodeError as error:  # a binary file, or another encoding
            raise LogError(
                f"{path}: expected a UTF-8 text CSV, got byte {error.object[error.start]:#04x}"
                f" ({error.reason})"
            ) from None


def read_csv(
    path: str | os.PathLike,
    columns: Mapping[str, str] | None = None,
    *,
    joint_names: Sequence[str] | None = None,
    time_unit: str = "s",
    delimiter: str = ",",
    clean: bool = True,
) -> JointLog:
    """A log from a CSV file.

    Args:
        path: the file.
        columns: a map from the default names (``t``, ``q_<joint>``, ...) to the file's
            column names, for other layouts (``ndo_pin.logs.columns``).
        joint_names: the joints to read, in this order; every ``q_`` column if omitted.
        time_unit: ``"s"`` (float seconds) or ``"ns"`` (integer nanoseconds, ROS-style:
            kept as integers until the first stamp is subtracted).
        delimiter: the field separator.
        clean: drop malformed and bad rows with a count (``log.cleaning``) and a warning;
            ``False`` refuses the first one instead.

    Raises:
        LogNotFoundError: no such file.
        LogError: no header, missing or duplicate columns, no usable row, or (``clean=False``)
            a bad row; the message names the file, the line and the column.
    """
    if time_unit not in ("s", "ns"):
        raise LogError(f"expected time_unit 's' or 'ns', got {time_unit!r}")
    start_ns, header, rows, malformed, first_bad = 0, None, [], 0, None
    numbers: list[int] = []
    for number, line in _lines(path):
        if not line.strip():
            continue
        if line.lstrip().startswith("#"):
            match = _START.match(line.strip())
            start_ns = int(match.group(1)) if match and header is None else start_ns
            continue
        fields = next(csv.reader([line], delimiter=delimiter))
        if header is None:
            header = canonical_header(fields, columns, path)
            joints, index = resolve(header, path, joint_names)
            numeric = [index["t"]] + [i for p in PREFIXES if index[p] for i in index[p]]
            label = index["label"]
            continue
        problem = _parse(fields, header, numeric, time_unit, finite=not clean)
        if isinstance(problem, str):
            if not clean:
                raise LogError(f"{path}: line {number}: {problem}; clean=True (--clean) drops it")
            malformed += 1
            first_bad = first_bad or f"line {number}: {problem}"
            continue
        rows.append(problem if label is None else (problem, fields[label]))
        numbers.append(number)
    if header is None:
        raise LogError(f"{path}: expected a header row and samples, got no header")
    if not rows:
        why = f"{malformed} malformed; {first_bad}" if malformed else "a header but no samples"
        raise LogError(f"{path}: no usable rows ({why})")
    values = np.array([r[0] if label is not None else r for r in rows], dtype=object)
    labels = None if label is None else [r[1] for r in rows]
    return _assemble(path, values, labels, joints, index, time_unit, start_ns, malformed, clean)


def _parse(fields, header, numeric, time_unit, finite=False):
    """The numeric fields of a row, or a message saying why it is malformed (or, with
    ``finite``, not finite: the strict reader names the column)."""
    if len(fields) != len(header):
        return f"expected {len(header)} fields, got {len(fields)} (truncated or extra)"
    out = []
    for i in numeric:
        text = fields[i].strip()
        try:
            out.append(int(text) if (i == numeric[0] and time_unit == "ns") else float(text))
        except ValueError:
            return f"column {header[i]!r}: expected a number, got {text!r}"
        if finite and not math.isfinite(out[-1]):
            return f"column {header[i]!r}: expected a finite number, got {text!r}"
    return out


def _assemble(path, values, labels, joints, index, time_unit, start_ns, malformed, clean):
    stamps = values[:, 0]
    numeric = np.array(values[:, 1:], dtype=float)
    blocks, offset = {}, 0
    for prefix in PREFIXES:
        if index[prefix]:
            blocks[prefix] = numeric[:, offset : offset + len(joints)]
            offset += len(joints)
    return log_from_blocks(
        stamps,
        blocks,
        time_unit=time_unit,
        start_ns=start_ns,
        joints=joints,
        labels=labels,
        clean=clean,
        source=str(path),
        malformed=malformed,
    )
