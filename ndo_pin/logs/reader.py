"""One entry point for every log file format, chosen by the path."""

from __future__ import annotations

import os
from pathlib import Path

from ndo_pin.errors import LogError, LogNotFoundError
from ndo_pin.logs.joint_log import JointLog

__all__ = ["LOG_SUFFIXES", "read_log"]

LOG_SUFFIXES = {
    ".csv": "csv",
    ".parquet": "parquet",
    ".pq": "parquet",
    ".bag": "bag",
    ".db3": "bag",
    ".mcap": "bag",
}


def read_log(path: str | os.PathLike, topic: str | None = None, **kwargs) -> JointLog:
    """Read a CSV, Parquet or bag log: the suffix decides (a directory is a ROS 2 bag).

    Args:
        path: ``.csv``, ``.parquet``/``.pq``, ``.bag`` (ROS 1), ``.db3``/``.mcap`` or a ROS 2
            bag directory.
        topic: the JointState topic of a bag (ignored for tables).
        **kwargs: passed to the reader (``columns``, ``time_unit``, ``clean``, ...).

    Raises:
        LogNotFoundError: no such file or directory.
        LogError: a suffix that is none of these, or what the reader raises.
    """
    path = Path(path)
    if not path.exists():
        raise LogNotFoundError(f"{path}: no such log file")
    kind = "bag" if path.is_dir() else LOG_SUFFIXES.get(path.suffix.lower())
    if kind is None:
        raise LogError(
            f"{path}: unknown log format {path.suffix!r}; expected one of"
            f" {sorted(LOG_SUFFIXES)} or a ROS 2 bag directory"
        )
    if kind == "bag":
        return JointLog.read_bag(path, topic, **kwargs)
    if kind == "csv":
        return JointLog.read_csv(path, **kwargs)
    return JointLog.read_parquet(path, **kwargs)
