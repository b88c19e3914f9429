"""The file methods of ``JointLog`` (its readers and writers), kept apart from the data.

Each method imports its format's module when called: pyarrow and rosbags load only when a
Parquet file or a bag is used.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ndo_pin.logs.joint_log import JointLog

__all__ = ["LogFiles"]


class LogFiles:
    """``read_csv``, ``read_parquet``, ``read_bag`` and ``write_*``, mixed into ``JointLog``."""

    @classmethod
    def read_csv(cls, path, columns=None, **kwargs) -> JointLog:
        """A log from a CSV file: ``ndo_pin.logs.csv_io.read_csv`` (default column names
        ``t``, ``q_<joint>``, ``dq_<joint>``, ``tau_<joint>``; ``columns`` maps others)."""
        from ndo_pin.logs.csv_io import read_csv

        return read_csv(path, columns, **kwargs)

    @classmethod
    def read_parquet(cls, path, columns=None, **kwargs) -> JointLog:
        """A log from a Parquet file: ``ndo_pin.logs.parquet_io.read_parquet``."""
        from ndo_pin.logs.parquet_io import read_parquet

        return read_parquet(path, columns, **kwargs)

    @classmethod
    def read_bag(cls, path, topic: str | None = None, **kwargs) -> JointLog:
        """A log from a ROS 2 (sqlite3, MCAP) or ROS 1 bag of JointState messages:
        ``ndo_pin.logs.bag_io.read_bag``."""
        from ndo_pin.logs.bag_io import read_bag

        return read_bag(path, topic, **kwargs)

    def write_csv(self, path) -> None:
        """Write a CSV file that ``read_csv`` reads back bit for bit."""
        from ndo_pin.logs.csv_io import write_csv

        write_csv(self, path)

    def write_parquet(self, path) -> None:
        """Write a Parquet file that ``read_parquet`` reads back bit for bit."""
        from ndo_pin.logs.parquet_io import write_parquet

        write_parquet(self, path)

    def write_bag(self, path, topic: str = "/joint_states", format: str = "sqlite3") -> None:
        """Write a bag (``"sqlite3"``, ``"mcap"`` or ``"ros1"``) of JointState messages."""
        from ndo_pin.logs.bag_io import write_bag

        write_bag(self, path, topic, format)
