"""What changed in a CSV that ndo_pin wrote and someone edited: read with a warning, not refused.

A CSV is the log people edit: a spreadsheet reorders its columns, rows get deleted, a value
fixed or blanked. Besides the whole-file digest (``ndo_pin.logs.digest``, which depends on
the order of the joints), ``write_csv`` puts in its first comment the row count and a short
digest of each column, named by the column's default name and its values:
``rows=<N> end=<the last t> columns=<12 hex digits per column, sorted>``. On reading:

* the same columns in another order, row for row, are the same log: read without a word
  (the joints come in the file's order, as always);
* anything else reads with a ``LogEditWarning`` that says what differs: rows missing (the
  file cut short, naming the rows lost, or rows removed), rows added, or the columns whose
  values or names differ, by name. The rows are then cleaned as any file's are (a NaN row is
  dropped and counted).

A file written before these keys (the digest alone) warns that its content differs, without
details. A file whose ``sha256=`` key was removed is read as any other file, unchecked.
"""

from __future__ import annotations

import hashlib
import re
import warnings
from collections.abc import Mapping, Sequence

import numpy as np

from ndo_pin.errors import NdoWarning

__all__ = [
    "LogEditWarning",
    "column_digests",
    "describe_edits",
    "edit_keys",
    "parse_edit_keys",
    "warn_edits",
]

_ROWS = re.compile(r"\brows=(\d+)")
_END = re.compile(r"\bend=(\S+)")
_COLUMNS = re.compile(r"\bcolumns=([0-9a-f,]+)")
SHORT = 12  # hex digits per column: a changed column passes unseen with probability 2^-48
LISTED = 6  # columns named in a warning before "and k more"


class LogEditWarning(NdoWarning):
    """A file ndo_pin wrote differs from what it wrote (edited, cut short): read, and what
    differs is said."""


def column_digests(
    time: np.ndarray,
    blocks: Mapping[str, np.ndarray | None],
    joint_names: Sequence[str],
    labels: Sequence[str] | None = None,
    start_ns: int = 0,
) -> dict[str, str]:
    """Per column, by its default name (``t``, ``q_<j>``, ..., ``label``): the first
    ``SHORT`` hex digits of SHA-256 of the name and the values as read (float64 or int64);
    and ``start_ns``, the comment's absolute time of t = 0 [ns]."""

    def short(name: str, data: bytes) -> str:
        sha = hashlib.sha256(name.encode("utf-8", "surrogatepass") + b"\0" + data)
        return sha.hexdigest()[:SHORT]

    kind = "i8" if np.asarray(time).dtype.kind in "iu" else "f8"
    found = {"start_ns": short("start_ns", str(int(start_ns)).encode())}
    found["t"] = short("t", np.ascontiguousarray(time, dtype=kind).tobytes())
    for prefix, values in blocks.items():
        if values is None:
            continue
        values = np.asarray(values, dtype="f8")
        for j, joint in enumerate(joint_names):
            name = f"{prefix}_{joint}"
            found[name] = short(name, np.ascontiguousarray(values[:, j]).tobytes())
    if labels is not None:
        text = "\0".join(map(str, labels)).encode("utf-8", "surrogatepass")
        found["label"] = short("label", text)
    return found


def edit_keys(rows: int, end: float, digests: Mapping[str, str]) -> str:
    """The comment's ``rows=N end=t columns=...`` for a file of ``rows`` samples whose last
    time stamp is ``end``."""
    return f"rows={int(rows)} end={float(end)!r} columns={','.join(sorted(digests.values()))}"


def parse_edit_keys(comment: str) -> tuple[int | None, float | None, frozenset[str] | None]:
    """(rows, end, column digests) from a comment line, None for a key it does not hold."""
    rows, end, columns = _ROWS.search(comment), _END.search(comment), _COLUMNS.search(comment)
    try:
        last = None if end is None else float(end.group(1))
    except ValueError:
        last = None
    return (
        None if rows is None else int(rows.group(1)),
        last,
        None if columns is None else frozenset(c for c in columns.group(1).split(",") if c),
    )


def describe_edits(
    keys: tuple[int | None, float | None, frozenset[str] | None],
    found: Mapping[str, str],
    rows: int,
    last: float | None = None,
    unreadable: str | None = None,
    cut: bool = False,
) -> str | None:
    """What differs between the file as written and as read, or None if it is the same log
    (the same columns, in any order). ``keys``: ``parse_edit_keys`` of the comment;
    ``found``: ``column_digests`` of what was read; ``rows``: the rows read, the last at
    ``last`` [s]; ``unreadable``: the reader's note on the first row it could not parse, if
    any; ``cut``: whether the file's last line is incomplete (no line break)."""
    written_rows, end, written = keys
    if written_rows is None or written is None:
        return "its content differs from what ndo_pin wrote (no details: an older file)"
    if rows < written_rows:
        lost = f"rows {rows + 1}–{written_rows}" if written_rows - rows > 1 else f"row {rows + 1}"
        if cut:
            return (
                f"the file is cut short: {rows} of the {written_rows} rows ndo_pin wrote are"
                f" complete, {lost} missing ({unreadable})"
            )
        why = f"; {unreadable}" if unreadable else ""
        missing = f"{written_rows - rows} of the {written_rows} rows ndo_pin wrote are missing"
        if end is not None and last is not None and last < end:
            return (
                f"{missing}: the file ends at t = {last!r} s, ndo_pin's last row was at"
                f" t = {end!r} s (cut short? then {lost} are missing{why})"
            )
        return f"{missing} (removed or unreadable{why})"
    if cut and rows == written_rows:
        return f"the file is cut short inside its last row (row {rows}): its values are incomplete"
    if rows > written_rows:
        return f"{rows - written_rows} rows more than the {written_rows} ndo_pin wrote"
    changed = sorted(name for name, digest in found.items() if digest not in written)
    gone = len(written - set(found.values()))
    if not changed and not gone:
        return None
    named = ", ".join(changed[:LISTED]) + (
        f" and {len(changed) - LISTED} more" if len(changed) > LISTED else ""
    )
    parts = [f"values differ from what ndo_pin wrote in {named}"] if changed else []
    if gone > len(changed):
        parts.append(f"{gone - len(changed)} column(s) ndo_pin wrote are not read")
    return "; ".join(parts)


def warn_edits(source: str, what: str | None) -> None:
    """Warn (``LogEditWarning``) that ``source`` was edited, saying ``what``; nothing for None."""
    if what is not None:
        warnings.warn(
            f"{source}: {what}; read as it is now (to silence this for a file edited on"
            " purpose, remove the sha256= key from its first line)",
            LogEditWarning,
            stacklevel=4,
        )
