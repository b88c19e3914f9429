"""ROS bags of ``sensor_msgs/JointState``: ROS 2 (sqlite3, MCAP) and ROS 1, via ``rosbags``.

``rosbags`` (pure Python, no ROS install) reads and writes the bags. Each message gives a
sample: ``header.stamp`` (the bag's receive time where the stamp is zero), and position,
velocity and effort in the order of its ``name`` list, which may change from message to
message. Stamps stay integer nanoseconds until the first kept one is subtracted
(``JointLog.from_stamps``). A message whose arrays do not match its names, or that lacks a
joint of the first message, is ``malformed``: dropped and counted with the other cleaning
rules. A bag without velocities gives ``dq = None``; without efforts it is refused.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ndo_pin.errors import LogError, NdoError
from ndo_pin.logs.digest import DIGEST_TOPIC, MessageDigest, check_digest
from ndo_pin.logs.drive_gains import require_torques
from ndo_pin.logs.joint_log import JointLog
from ndo_pin.logs.paths import as_path, atomic_output, bag_files

__all__ = ["BAG_FORMATS", "JOINT_STATE", "read_bag", "write_bag"]

BAG_FORMATS = ("sqlite3", "mcap", "ros1")
JOINT_STATE = "sensor_msgs/msg/JointState"
STRING = "std_msgs/msg/String"


def _typestore(ros1: bool):
    from rosbags.typesys import Stores, get_typestore

    return get_typestore(Stores.ROS1_NOETIC if ros1 else Stores.ROS2_HUMBLE)


def write_bag(
    log: JointLog, path: str | os.PathLike, topic: str = "/joint_states", format: str = "sqlite3"
) -> None:
    """Write the log as JointState messages stamped ``log.stamps_ns``.

    Args:
        log: the log (ground truth and labels are not written: JointState has no place).
        path: a new ROS 2 bag directory, or a ROS 1 ``.bag`` file; must not exist.
        topic: the topic name.
        format: ``"sqlite3"`` or ``"mcap"`` (ROS 2) or ``"ros1"``.

    The bag is written beside ``path`` and moved there at the end
    (``ndo_pin.logs.paths.atomic_output``): a failed write leaves nothing. rosbags (and so
    ``read_bag``) reads a path ending in ``.bag`` as ROS 1 and any other as ROS 2, so a
    ROS 1 bag must be named ``*.bag`` and a ROS 2 bag must not.

    Raises:
        LogError: an unknown format, a path that exists, or a name of the other kind.
    """
    if not isinstance(format, str) or format not in BAG_FORMATS:
        raise LogError(f"expected a bag format in {BAG_FORMATS}, got {format!r:.40}")
    if not isinstance(topic, str) or not topic.startswith("/"):
        raise LogError(f"expected topic as a ROS name starting with '/', got {topic!r:.80}")
    path = as_path(path, "bag")
    if log.tau is None:  # JointState's effort holds torques: a bag keeps no currents
        require_torques(log, "a bag (JointState effort)")
    if os.path.lexists(path):
        raise LogError(f"{path}: exists already; a bag is written to a new path")
    ros1 = format == "ros1"
    if ros1 != (Path(path).suffix == ".bag"):
        wanted = "named *.bag" if ros1 else "a directory not named *.bag"
        raise LogError(
            f"{path}: a {format} bag must be {wanted} (rosbags, and read_bag, take *.bag for"
            " ROS 1 and any other name for a ROS 2 bag directory)"
        )
    with atomic_output(path) as target:
        _write(log, target, topic, format)


def _write(log: JointLog, path: Path, topic: str, format: str) -> None:
    ros1 = format == "ros1"
    store = _typestore(ros1)
    types = store.types
    names = list(log.joint_names)
    empty = np.zeros(0)
    if ros1:
        from rosbags.rosbag1 import Writer

        writer, serialize = Writer(Path(path)), store.serialize_ros1
    else:
        from rosbags.rosbag2 import StoragePlugin, Writer

        plugin = StoragePlugin.MCAP if format == "mcap" else StoragePlugin.SQLITE3
        writer = Writer(Path(path), version=9, storage_plugin=plugin)
        serialize = store.serialize_cdr
    digest = MessageDigest()
    for k, stamp in enumerate(log.stamps_ns.tolist()):
        velocity = empty if log.dq is None else log.dq[k]
        digest.add(stamp, log.joint_names, log.q[k], velocity, log.tau[k])
    digest = digest.hexdigest()
    with writer:
        # The digest goes first: a bag cut short keeps it and loses rows, and is refused.
        check = writer.add_connection(DIGEST_TOPIC, STRING, typestore=store)
        text = types[STRING](data=f"sha256={digest}")
        writer.write(check, int(log.stamps_ns[0]), serialize(text, STRING))
        connection = writer.add_connection(topic, JOINT_STATE, typestore=store)
        for k, stamp in enumerate(log.stamps_ns.tolist()):
            sec, nanosec = divmod(int(stamp), 1_000_000_000)
            header = dict(stamp=types["builtin_interfaces/msg/Time"](sec=sec, nanosec=nanosec))
            if ros1:
                header["seq"] = k
            message = types[JOINT_STATE](
                header=types["std_msgs/msg/Header"](frame_id="", **header),
                name=names,
                position=np.ascontiguousarray(log.q[k]),
                velocity=empty if log.dq is None else np.ascontiguousarray(log.dq[k]),
                effort=np.ascontiguousarray(log.tau[k]),
            )
            writer.write(connection, int(stamp), serialize(message, JOINT_STATE))


def _pick_topic(reader, topic: str | None, path) -> list:
    states = [c for c in reader.connections if c.msgtype == JOINT_STATE]
    topics = sorted({c.topic for c in states})
    if topic is None:
        if len(topics) != 1:
            raise LogError(
                f"{path}: expected one JointState topic or topic=..., found {topics}"
                f" (all topics: {sorted({c.topic for c in reader.connections})})"
            )
        topic = topics[0]
    chosen = [c for c in states if c.topic == topic]
    if not chosen:
        raise LogError(f"{path}: no JointState messages on {topic!r}; JointState topics {topics}")
    return chosen


def read_bag(
    path: str | os.PathLike,
    topic: str | None = None,
    *,
    joint_names: Sequence[str] | None = None,
    clean: bool = True,
) -> JointLog:
    """A log from the JointState messages of a ROS 2 (sqlite3 or MCAP) or ROS 1 bag.

    Args:
        path: a ROS 2 bag directory (or its ``.db3``/``.mcap`` file) or a ROS 1 ``.bag``.
        topic: the JointState topic; the only one if omitted.
        joint_names: the joints to read, in this order; the first message's if omitted.
        clean: drop malformed and bad messages with a count and a warning, or refuse them.

    Raises:
        LogNotFoundError: no such bag.
        LogError: not a bag, no or several JointState topics, no efforts, no usable message.
    """
    bag, ros1 = bag_files(path)
    path = Path(path)
    if joint_names is not None and (
        isinstance(joint_names, str) or not all(isinstance(j, str) for j in joint_names)
    ):
        raise LogError(f"expected joint_names as a list of strings, got {joint_names!r:.80}")
    try:
        stamps, rows, malformed, names = _messages(bag, ros1, topic, joint_names, path)
    except NdoError:
        raise
    except Exception as error:  # rosbags, its YAML, sqlite3 and mcap readers, on a bad file
        what = f"{type(error).__name__}: {error}"[:300]
        raise LogError(f"{path}: not a readable ROS bag ({what})") from None
    if not rows:
        lacking = "" if joint_names is None else f"; or they lack one of {list(joint_names)}"
        raise LogError(
            f"{path}: no usable JointState messages ({malformed} malformed: names and arrays"
            f" of different lengths{lacking})"
        )
    q, dq, tau = (np.array([row[i] for row in rows]) for i in range(3))
    if np.isnan(tau).all():
        raise LogError(f"{path}: the JointState messages carry no effort (torque)")
    velocity = None if np.isnan(dq).all() else dq
    return JointLog.from_stamps(
        stamps,
        q,
        tau,
        dq=velocity,
        joint_names=names,
        clean=clean,
        source=str(path),
        malformed=malformed,
    )


def _messages(bag: Path, ros1: bool, topic, joint_names, path):
    """Stamps [ns], rows (q, dq, tau) and the count of malformed messages of the topic."""
    from rosbags.highlevel import AnyReader

    reader = AnyReader([bag], default_typestore=_typestore(ros1))
    reader.open()
    try:
        stamps, rows, malformed, names, digests = [], [], 0, joint_names, []
        checks = [c for c in reader.connections if c.topic == DIGEST_TOPIC and c.msgtype == STRING]
        found = MessageDigest()
        chosen = [*checks, *_pick_topic(reader, topic, path)]
        for connection, received, raw in reader.messages(chosen):
            message = reader.deserialize(raw, connection.msgtype)
            if connection.topic == DIGEST_TOPIC and connection.msgtype == STRING:
                digests.append(message.data.removeprefix("sha256="))
                continue
            stamp = message.header.stamp.sec * 1_000_000_000 + message.header.stamp.nanosec
            fields = (message.position, message.velocity, message.effort)
            found.add(stamp or received, message.name, *fields)
            names = list(message.name) if names is None else names
            row = _row(message, names)
            if row is None:
                malformed += 1
                continue
            stamps.append(stamp or received)
            rows.append(row)
    finally:
        reader.close()
    if digests:  # a bag of ndo_pin's own: one digest, of every message as written
        check_digest(digests[0], found.hexdigest() if len(digests) == 1 else "", str(path))
    return stamps, rows, malformed, names


def _row(message, names: Sequence[str]):
    """(q, dq, tau) in ``names`` order; NaN where a whole field is empty; None if malformed."""
    order = {name: i for i, name in enumerate(message.name)}
    if len(order) != len(message.name) or any(name not in order for name in names):
        return None
    index = [order[name] for name in names]
    out = []
    for field in (message.position, message.velocity, message.effort):
        values = np.asarray(field, dtype=float)
        if len(values) == 0 and field is not message.position:
            out.append(np.full(len(names), np.nan))
        elif len(values) != len(order):
            return None
        else:
            out.append(values[index])
    return out
