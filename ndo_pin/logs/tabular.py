"""A ``JointLog`` from the columns a tabular reader (CSV, Parquet) found.

Both readers resolve their header to the same blocks (``q``, ``tau``, optional ``dq``,
``f_ext``, ``f_dis``, each (N, nv)) and a time column in ``"s"`` or integer ``"ns"``; this
is where those become a log, so the two formats cannot drift apart.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from ndo_pin.logs.digest import check_digest, content_digest
from ndo_pin.logs.joint_log import JointLog

__all__ = ["log_from_blocks"]


def log_from_blocks(
    time: np.ndarray,
    blocks: Mapping[str, np.ndarray],
    *,
    time_unit: str,
    start_ns: int,
    joints: Sequence[str],
    labels: np.ndarray | None,
    clean: bool,
    source: str,
    malformed: int = 0,
    digest: str | None = None,
) -> JointLog:
    """The log of one file.

    Args:
        time: the time column (N,): seconds, or integer nanoseconds if ``time_unit == "ns"``.
        blocks: prefix -> (N, nv) columns; ``"q"`` and ``"tau"`` or ``"current"`` are required.
        time_unit: ``"s"`` or ``"ns"``.
        start_ns: the wall-clock start [ns] of a log in seconds (ignored for ``"ns"``).
        joints: joint names, in column order.
        labels: per-sample labels (N,) or None.
        clean: drop bad rows (True) or refuse them (False).
        source: the file, for messages and the report.
        malformed: rows the reader could not parse, to add to the report.
        digest: the file's ``ndo_pin.logs.digest`` (None if it has none), checked against
            the rows read before anything is cleaned.

    Raises:
        LogError: the rows do not match ``digest``, or what ``JointLog`` raises.
    """
    if digest is not None:
        seconds = time_unit == "s" or np.asarray(time).dtype.kind not in "iuO"
        stamps = np.asarray(time, dtype=float if seconds else np.int64)
        found = content_digest(stamps, blocks, joints, start_ns if seconds else 0, labels)
        check_digest(digest, found, source)
    kwargs = dict(
        dq=blocks.get("dq"),
        joint_names=joints,
        f_ext=blocks.get("f_ext"),
        f_dis=blocks.get("f_dis"),
        current=blocks.get("current"),
        labels=labels,
        clean=clean,
        source=source,
        malformed=malformed,
    )
    if time_unit == "ns":
        return JointLog.from_stamps(time, blocks["q"], blocks.get("tau"), **kwargs)
    t = np.array(time, dtype=float)
    return JointLog.from_arrays(t, blocks["q"], blocks.get("tau"), start_ns=start_ns, **kwargs)
