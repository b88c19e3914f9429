"""One entry point for every log file format, chosen by the path."""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence

from ndo_pin.errors import LogError, LogNotFoundError
from ndo_pin.logs.joint_log import JointLog
from ndo_pin.logs.paths import as_path

__all__ = ["LOG_SUFFIXES", "read_log"]

LOG_SUFFIXES = {
    ".csv": "csv",
    ".parquet": "parquet",
    ".pq": "parquet",
    ".bag": "bag",
    ".db3": "bag",
    ".mcap": "bag",
}


def read_log(
    path: str | os.PathLike,
    topic: str | None = None,
    *,
    columns: Mapping[str, str] | None = None,
    time_unit: str | None = None,
    delimiter: str | None = None,
    joint_names: Sequence[str] | None = None,
    clean: bool = True,
) -> JointLog:
    """Read a CSV, Parquet or bag log: the suffix decides (a directory is a ROS 2 bag).

    Args:
        path: ``.csv``, ``.parquet``/``.pq``, ``.bag`` (ROS 1), ``.db3``/``.mcap`` or a ROS 2
            bag directory.
        topic: the JointState topic of a bag (ignored for tables, which have none).
        columns: a CSV or Parquet column map (``ndo_pin.logs.columns``).
        time_unit: a CSV or Parquet time column's unit, ``"s"`` (default) or ``"ns"``.
        delimiter: a CSV's field separator (default ``","``).
        joint_names: the joints to read, in this order (every format): the log's other
            joints are not read at all, so their columns may be incomplete.
        clean: drop bad rows with a count and a warning (True) or refuse them.

    Raises:
        LogNotFoundError: no such file or directory.
        LogError: a suffix that is none of these, an option the format does not have, or
            what the reader raises.
    """
    path = as_path(path)
    if not os.path.lexists(path):
        raise LogNotFoundError(f"{path}: no such log file")
    kind = "bag" if path.is_dir() else LOG_SUFFIXES.get(path.suffix.lower())
    if kind is None:
        raise LogError(
            f"{path}: unknown log format {path.suffix!r}; expected one of"
            f" {sorted(LOG_SUFFIXES)} or a ROS 2 bag directory"
        )
    table = {"columns": columns, "time_unit": time_unit, "delimiter": delimiter}
    if kind == "bag":
        given = sorted(name for name, value in table.items() if value is not None)
        if given:
            raise LogError(f"{path}: a bag has no {', '.join(given)} (options of CSV and Parquet)")
        return JointLog.read_bag(path, topic, joint_names=joint_names, clean=clean)
    options = {name: value for name, value in table.items() if value is not None}
    if kind == "parquet" and "delimiter" in options:
        raise LogError(f"{path}: a Parquet file has no delimiter (an option of CSV)")
    reader = JointLog.read_csv if kind == "csv" else JointLog.read_parquet
    return reader(path, joint_names=joint_names, clean=clean, **options)
