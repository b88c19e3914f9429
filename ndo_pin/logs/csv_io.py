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

from ndo_pin.errors import LogError
from ndo_pin.logs.columns import (
    PREFIXES,
    canonical_header,
    check_time_unit,
    log_blocks,
    log_columns,
    resolve,
)
from ndo_pin.logs.digest import check_digest, content_digest
from ndo_pin.logs.joint_log import JointLog
from ndo_pin.logs.paths import atomic_output, open_text
from ndo_pin.logs.tabular import log_from_blocks

__all__ = ["read_csv", "write_csv"]

_START = re.compile(r"start_ns=(-?\d+)")
_DIGEST = re.compile(r"sha256=([0-9a-f]{64})")


def write_csv(log: JointLog, path: str | os.PathLike) -> None:
    """Write the log with the default column names (t in seconds), exactly; atomically
    (``ndo_pin.logs.paths.atomic_output``). Labels and names with commas, quotes or line
    breaks are quoted, as ``read_csv`` reads them."""
    table = log_columns(log)
    names = list(table)
    with atomic_output(path) as target, open(target, "w", newline="", encoding="utf-8") as stream:
        digest = content_digest(log.t, log_blocks(log), log.joint_names, log.start_ns, log.labels)
        stream.write(f"# ndo_pin JointLog start_ns={int(log.start_ns)} sha256={digest}\n")
        writer = csv.writer(stream)
        writer.writerow(names)
        numeric = np.column_stack([table[name] for name in names if name != "label"])
        labels = table.get("label")
        for k, row in enumerate(numeric.tolist()):
            fields = [repr(value) for value in row]
            writer.writerow(fields if labels is None else [*fields, labels[k]])


def _records(stream, path, delimiter: str, state: dict):
    """(line number, fields) of each CSV record; ``state["start_ns"]`` gets the first
    ``start_ns`` comment's value.

    ``#`` comments and blank lines are skipped between records only: inside a quoted field
    that spans lines (a label with a line break) every line belongs to the field. A record
    the csv module cannot parse (a field beyond its 131,072-character limit) comes as its
    error message instead of fields.
    """
    state.update(inside=False, line=0, first=0, start_ns=None, digest=None, header=False)

    def lines():
        for number, line in enumerate(stream, start=1):
            state["line"] = number
            line = line.removeprefix("\ufeff") if number == 1 else line  # a text stream's BOM
            if not state["inside"]:
                stripped = line.strip()
                if not stripped:
                    continue
                if stripped.startswith("#"):
                    # Each key on its own: a damaged word leaves the other one readable.
                    for key, pattern in (("start_ns", _START), ("digest", _DIGEST)):
                        match = pattern.search(stripped)
                        if match and state[key] is None and not state["header"]:
                            state[key] = match.group(1)
                    continue
                state["inside"], state["first"] = True, number
            yield line

    reader = csv.reader(lines(), delimiter=delimiter, strict=False)
    while True:
        try:
            fields = next(reader)
        except StopIteration:
            return
        except csv.Error as error:
            fields = f"unreadable CSV ({error})"
        except UnicodeDecodeError as error:  # a binary file, or another encoding
            raise LogError(
                f"{path}: expected a UTF-8 text CSV, got byte {error.object[error.start]:#04x}"
                f" near line {state['line'] + 1} ({error.reason})"
            ) from None
        state["inside"], state["header"] = False, True
        yield state["first"], fields


def _delimiter(value: object) -> str:
    if not (isinstance(value, str) and len(value) == 1) or value in '\r\n"#':
        raise LogError(
            "expected delimiter as one character other than a quote, '#' or a line break,"
            f" got {value!r:.40}"
        )
    return value


def read_csv(
    path,
    columns: Mapping[str, str] | None = None,
    *,
    joint_names: Sequence[str] | None = None,
    time_unit: str = "s",
    delimiter: str = ",",
    clean: bool = True,
) -> JointLog:
    """A log from a CSV file.

    Args:
        path: the file (a path, or an open file in text or binary mode, read from where it
            stands and left open). UTF-8, with or without a byte order mark.
        columns: a map from the default names (``t``, ``q_<joint>``, ...) to the file's
            column names, for other layouts (``ndo_pin.logs.columns``).
        joint_names: the joints to read, in this order; if omitted, every ``<j>`` with both
            a ``q_<j>`` and a ``tau_<j>`` column (``ndo_pin.logs.columns``).
        time_unit: ``"s"`` (float seconds) or ``"ns"`` (integer nanoseconds, ROS-style:
            kept as integers until the first stamp is subtracted).
        delimiter: the field separator, one character.
        clean: drop malformed and bad rows with a count (``log.cleaning``) and a warning;
            ``False`` refuses the first one instead.

    Raises:
        LogNotFoundError: no such file.
        LogError: not a regular readable UTF-8 file, no header, missing or duplicate
            columns, no usable row, bad arguments, or (``clean=False``) a bad row; the
            message names the file, the line and the column.
    """
    time_unit, delimiter = check_time_unit(time_unit), _delimiter(delimiter)
    header, rows, malformed, first_bad = None, [], 0, None
    state: dict = {}
    with open_text(path) as (stream, path):
        for number, fields in _records(stream, path, delimiter, state):
            if header is None:
                if isinstance(fields, str):
                    raise LogError(f"{path}: line {number}: the header is {fields}")
                header = canonical_header(fields, columns, path)
                joints, index = resolve(header, path, joint_names)
                numeric = [index["t"]] + [i for p in PREFIXES if index[p] for i in index[p]]
                label = index["label"]
                continue
            problem = fields if isinstance(fields, str) else _parse(
                fields, header, numeric, time_unit, finite=not clean
            )  # fmt: skip
            if isinstance(problem, str):
                if not clean:
                    raise LogError(
                        f"{path}: line {number}: {problem}; clean=True (--clean) drops it"
                    )
                malformed += 1
                first_bad = first_bad or f"line {number}: {problem}"
                continue
            rows.append(problem if label is None else (problem, fields[label]))
    if header is None:
        raise LogError(f"{path}: expected a header row and samples, got no header")
    if not rows:
        why = f"{malformed} malformed; {first_bad}" if malformed else "a header but no samples"
        raise LogError(f"{path}: no usable rows ({why})")
    start_ns = 0 if state["start_ns"] is None else int(state["start_ns"])
    values = np.array([r[0] if label is not None else r for r in rows], dtype=object)
    labels = None if label is None else [r[1] for r in rows]
    # The digest covers the whole file's columns: a read of chosen joints is not checked.
    digest = state["digest"] if joint_names is None and columns is None else None
    if digest is not None and malformed:  # rows of ndo_pin's own file were lost
        check_digest(digest, "", path)
    return _assemble(
        path, values, labels, joints, index, time_unit, start_ns, malformed, clean, digest
    )


def _parse(fields, header, numeric, time_unit, finite=False):
    """The numeric fields of a row, or a message saying why it is malformed (or, with
    ``finite``, not finite: the strict reader names the column)."""
    if len(fields) != len(header):
        return f"expected {len(header)} fields, got {len(fields)} (truncated or extra)"
    out = []
    for i in numeric:
        text = fields[i].strip()
        stamp = i == numeric[0] and time_unit == "ns"
        try:
            out.append(int(text) if stamp else float(text))
        except ValueError:
            what = "an integer [ns] (time_unit='ns')" if stamp else "a number"
            return f"column {header[i]!r}: expected {what}, got {text[:40]!r}"
        if finite and not math.isfinite(out[-1]):
            return f"column {header[i]!r}: expected a finite number, got {text!r}"
    return out


def _assemble(path, values, labels, joints, index, time_unit, start_ns, malformed, clean, digest):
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
        digest=digest,
    )
