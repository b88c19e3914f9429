"""A ``JointLog``'s fields from what a caller or a reader passes, checked and cleaned.

Each ``checked_*`` function turns one raw field into the log's type (float [s] or [N·m]
arrays, a tuple of names, int64 [ns]) or raises a ``LogError`` that names the source and the
field; :func:`cleaned_fields` checks them all and drops the bad rows
(``ndo_pin.logs.cleaning``), as ``JointLog.from_arrays`` documents.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ndo_pin.checks import int64_number, integer, real_array
from ndo_pin.errors import InvalidInputError, LogError
from ndo_pin.logs.cleaning import clean_rows

__all__ = [
    "PER_JOINT",
    "checked_labels",
    "checked_matrix",
    "checked_names",
    "checked_stamps",
    "checked_start",
    "cleaned_fields",
]

PER_JOINT = ("q", "dq", "tau", "f_ext", "f_dis", "current")  # the (N, n) fields, one per joint


def checked_stamps(value: ArrayLike, source: str) -> np.ndarray:
    """Time stamps [s] as a float vector (N,): real numbers, one per sample."""
    try:
        t = real_array("t", value)
    except InvalidInputError as exc:  # complex (t + 1j), strings, booleans
        raise LogError(f"{source}: {exc}") from None
    if t.ndim != 1:
        raise LogError(f"{source}: expected t of shape (N,), got shape {t.shape}")
    if not len(t):
        raise LogError(f"{source}: expected at least one sample, got 0 rows")
    return t


def checked_names(value: object, width: int | None, source: str) -> tuple[str, ...] | None:
    """Joint names as a tuple of n strings (``None`` stays ``None``)."""
    if value is None:
        return None
    unordered = isinstance(value, str | bytes | set | frozenset | dict)
    if unordered or not hasattr(value, "__iter__"):
        raise LogError(f"{source}: expected joint_names as a list of strings, got {value!r:.80}")
    names = tuple(value)
    if not all(isinstance(name, str | np.str_) for name in names):
        raise LogError(f"{source}: expected joint_names as strings, got {list(names)!r:.120}")
    if width is not None and len(names) != width:
        raise LogError(f"{source}: expected {width} joint_names, got {len(names)}")
    # A table's header is read stripped (foreign files write "t, q_a"): such a name would
    # not come back from the package's own CSV or Parquet file.
    padded = [name for name in names if not name or name != name.strip()]
    if padded:
        raise LogError(
            f"{source}: expected joint names that are not empty and have no leading or trailing"
            f" whitespace, got {padded[0]!r}"
        )
    return tuple(str(name) for name in names)


def checked_start(value: object, source: str) -> int:
    """The absolute time of t = 0 [ns] as an int64-sized Python int."""
    try:
        return int64_number("start_ns", value)
    except InvalidInputError as exc:  # 'x', nan, None, 10**30
        raise LogError(f"{source}: {exc}") from None


def checked_matrix(name: str, value: ArrayLike, n: int, width: int | None) -> np.ndarray:
    """A per-joint field as a float copy (n, width) (``width`` None: any); (N,) for one joint."""
    try:
        array = real_array(name, value)  # a copy: the log's arrays are made read-only
    except InvalidInputError as exc:  # strings, booleans, complex, ragged rows
        raise LogError(str(exc)) from None
    if array.ndim == 1 and width == 1:
        array = array[:, None]
    if array.ndim != 2 or array.shape[0] != n or (width is not None and array.shape[1] != width):
        shape = f"({n}, {width if width is not None else 'n'})"
        raise LogError(f"expected {name} of shape {shape}, got shape {array.shape}")
    return array


def checked_labels(value: object, n: int, source: str) -> np.ndarray:
    """One label per sample as a str array (n,)."""
    if isinstance(value, str | bytes):
        raise LogError(f"{source}: expected labels as one string per sample, got {value!r:.80}")
    labels = np.array(value, dtype=str).reshape(-1)
    if labels.shape != (n,):
        raise LogError(f"{source}: expected labels of shape ({n},), got {labels.shape}")
    return labels


def cleaned_fields(
    t: ArrayLike,
    q: ArrayLike,
    tau: ArrayLike | None,
    dq: ArrayLike | None,
    joint_names: Sequence[str] | None,
    *,
    f_ext: ArrayLike | None,
    f_dis: ArrayLike | None,
    labels: ArrayLike | None,
    start_ns: int,
    clean: bool,
    source: str,
    malformed: int,
    current: ArrayLike | None = None,
) -> tuple[dict[str, Any], np.ndarray]:
    """The fields of ``JointLog.from_arrays``' log, and the mask of the rows it kept (N,).

    The arguments are those of ``JointLog.from_arrays`` (shapes and units there).

    Raises:
        LogError: neither ``tau`` nor ``current`` (a log needs one of them), or what the
            checks raise.
    """
    source = str(source)
    if tau is None and current is None:
        raise LogError(
            f"{source}: expected joint torques tau [N·m] or motor currents current [A], got neither"
        )
    t = checked_stamps(t, source)
    n = len(t)
    try:
        malformed = integer("malformed", malformed)
    except InvalidInputError as exc:
        raise LogError(f"{source}: {exc}") from None
    start_ns = checked_start(start_ns, source)
    joint_names = checked_names(joint_names, None, source)
    q = checked_matrix("q", q, n, None if joint_names is None else len(joint_names))
    width = q.shape[1]
    names = joint_names or tuple(f"joint_{i + 1}" for i in range(width))
    per_joint = {
        "q": q,
        "tau": None if tau is None else checked_matrix("tau", tau, n, width),
        "dq": None if dq is None else checked_matrix("dq", dq, n, width),
        "f_ext": None if f_ext is None else checked_matrix("f_ext", f_ext, n, width),
        "f_dis": None if f_dis is None else checked_matrix("f_dis", f_dis, n, width),
        "current": None if current is None else checked_matrix("current", current, n, width),
    }
    label_array = None if labels is None else checked_labels(labels, n, source)
    measured = [per_joint[k] for k in ("q", "dq", "tau", "current") if per_joint[k] is not None]
    truth = [per_joint[k] for k in ("f_ext", "f_dis") if per_joint[k] is not None]
    keep, report = clean_rows(
        t,
        measured + truth,
        measured=len(measured),
        source=source,
        malformed=malformed,
        strict=not clean,
    )
    kept = {k: None if a is None else a[keep] for k, a in per_joint.items()}
    fields = dict(
        t=t[keep],
        joint_names=names,
        labels=None if label_array is None else label_array[keep],
        start_ns=start_ns,
        source=source,
        cleaning=report,
        **kept,
    )
    return fields, keep
