"""A digest of a log's content, written with every file the package writes and checked on
reading: a damaged or cut Parquet file or bag of ndo_pin's own is refused instead of read as
other numbers; a CSV, the format people edit, is read with a warning saying what differs
(``ndo_pin.logs.edits``).

CSV and bags have no checksum of their own, and a Parquet file's page checksums do not
cover its metadata (``start_ns``, the joint names). The digest is SHA-256 of the values as
the reader sees them before cleaning (float64 and int64 bytes, names, labels), so it does
not depend on the format: ``digest(write(log))`` is what ``read`` recomputes. It is a
check against damage (a bit flip, a truncated copy, a lost row), not a signature: whoever
edits a file on purpose removes the digest (the CSV's ``sha256=`` comment, the Parquet key
``ndo_pin.sha256``, the bag topic ``/ndo_pin/digest``) to have it read as it is.
"""

from __future__ import annotations

import hashlib
from collections.abc import Mapping, Sequence

import numpy as np

from ndo_pin.errors import LogError

__all__ = ["DIGEST_TOPIC", "MessageDigest", "check_digest", "content_digest"]

DIGEST_TOPIC = "/ndo_pin/digest"
"""The bag topic (one ``std_msgs/msg/String``, ``sha256=<hex>``) holding a bag's digest."""


def content_digest(
    time: np.ndarray,
    blocks: Mapping[str, np.ndarray | None],
    joint_names: Sequence[str],
    start_ns: int = 0,
    labels: Sequence[str] | None = None,
) -> str:
    """SHA-256 (hex) of a log's rows as read, in order.

    Args:
        time: t [s] as float64, or stamps [ns] as int64, (N,).
        blocks: prefix (``q``, ``dq``, ``tau``, ``f_ext``, ``f_dis``, ``current``) -> (N, n)
            or None.
        joint_names: the n names, in column order.
        start_ns: the absolute time of t = 0 [ns] (0 for stamps).
        labels: per-row labels (N,) or None.
    """
    sha = hashlib.sha256(b"ndo_pin log v1\0")
    sha.update("\0".join(joint_names).encode("utf-8", "surrogatepass") + b"\0")
    sha.update(f"{int(start_ns)}\0".encode())
    kind = "i8" if np.asarray(time).dtype.kind in "iu" else "f8"
    sha.update(kind.encode() + np.ascontiguousarray(time, dtype=kind).tobytes())
    for prefix in ("q", "dq", "tau", "f_ext", "f_dis", "current"):
        values = blocks.get(prefix)
        if values is not None:
            sha.update(prefix.encode() + np.ascontiguousarray(values, dtype="f8").tobytes())
    if labels is not None:
        sha.update(b"labels\0" + "\0".join(map(str, labels)).encode("utf-8", "surrogatepass"))
    return sha.hexdigest()


class MessageDigest:
    """SHA-256 of a bag's JointState messages as stored, whichever joints are then read:
    per message its stamp [ns], names, positions, velocities and efforts."""

    def __init__(self) -> None:
        self._sha = hashlib.sha256(b"ndo_pin bag v1\0")

    def add(self, stamp: int, names: Sequence[str], *arrays) -> None:
        """One message's content."""
        self._sha.update(f"{int(stamp)}\0".encode() + "\0".join(names).encode() + b"\0")
        for values in arrays:
            data = np.ascontiguousarray(values, dtype="f8")
            self._sha.update(len(data).to_bytes(8, "little") + data.tobytes())

    def hexdigest(self) -> str:
        """The digest so far (hex)."""
        return self._sha.hexdigest()


def check_digest(expected: str | None, actual: str, source: str) -> None:
    """Nothing if ``expected`` is None (a file from elsewhere) or equal to ``actual``.

    Raises:
        LogError: the file differs from what ndo_pin wrote (damaged, cut, or edited).
    """
    if expected is not None and expected != actual:
        raise LogError(
            f"{source}: the content differs from what ndo_pin wrote (its SHA-256 digest does"
            " not match): the file is damaged or cut short; if it was edited on purpose, remove"
            " the digest to read it as it is (ndo_pin.logs.digest)"
        )
