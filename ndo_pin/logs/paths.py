"""The files of logs: what may be opened, and how the package writes them.

Reading: only a regular file is opened (a FIFO named ``run.bag`` or a symlink to
``/dev/zero`` would block a reader forever or feed it without end), and a ROS 2 bag
directory only when each of its files is regular. Writing: into a fresh hidden folder
beside the target, moved into place by ``os.replace`` at the end, so a failed or
interrupted write leaves neither a partial file nor the temporary folder behind.
"""

from __future__ import annotations

import contextlib
import io
import os
import shutil
import stat
import tempfile
from collections.abc import Iterator
from pathlib import Path

from ndo_pin.errors import LogError, LogNotFoundError

__all__ = ["as_path", "atomic_output", "bag_files", "open_text", "regular_file"]


def as_path(value: object, what: str = "log file") -> Path:
    """``value`` as a Path: a ``str`` or an ``os.PathLike``, else a LogError."""
    if isinstance(value, bytes):
        value = os.fsdecode(value)
    if not isinstance(value, str | os.PathLike) or not str(value):
        raise LogError(f"expected the {what} as a path (str or os.PathLike), got {value!r:.80}")
    return Path(value)


def _kind(mode: int) -> str:
    for test, name in ((stat.S_ISFIFO, "a FIFO"), (stat.S_ISCHR, "a character device"),
                       (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket"),
                       (stat.S_ISDIR, "a directory")):  # fmt: skip
        if test(mode):
            return name
    return "not a regular file"


def _stat(path: Path, what: str) -> os.stat_result:
    try:
        return os.stat(path)  # follows symlinks: a link to /dev/zero is a device
    except FileNotFoundError:
        raise LogNotFoundError(f"{path}: no such {what}") from None
    except OSError as error:
        raise LogError(f"{path}: cannot read the {what} ({error.strerror})") from None


def regular_file(path: str | os.PathLike, what: str = "log file") -> Path:
    """``path`` if it is a regular file (through symlinks), else a clear error.

    Raises:
        LogNotFoundError: nothing at ``path``.
        LogError: a FIFO, a device, a socket or a directory (named), or no permission.
    """
    path = as_path(path, what)
    mode = _stat(path, what).st_mode
    if not stat.S_ISREG(mode):
        raise LogError(f"{path}: expected a regular {what}, got {_kind(mode)}")
    return path


def bag_files(path: str | os.PathLike) -> tuple[Path, bool]:
    """The bag to open and whether it is ROS 1, after checking every file it holds.

    A ROS 1 bag is a regular ``*.bag`` file; a ROS 2 bag a directory (or its
    ``.db3``/``.mcap`` file) whose entries are regular files (or folders). rosbags takes
    ``*.bag`` for ROS 1 and anything else for ROS 2, so a directory named ``*.bag`` and a
    file of another name are refused here with that reason.

    Raises:
        LogNotFoundError: nothing at ``path``.
        LogError: an entry that is not a regular file, or a name rosbags would misread.
    """
    path = as_path(path, "bag")
    mode = _stat(path, "bag").st_mode
    if stat.S_ISREG(mode) and path.suffix.lower() in (".db3", ".mcap"):
        path, mode = path.parent, _stat(path.parent, "bag").st_mode
    if stat.S_ISDIR(mode):
        if path.suffix == ".bag":
            raise LogError(
                f"{path}: a directory named *.bag; rosbags reads *.bag as a ROS 1 file, so a"
                " ROS 2 bag directory needs another name"
            )
        for entry in sorted(path.iterdir()):
            entry_mode = _stat(entry, "bag file").st_mode
            if not (stat.S_ISREG(entry_mode) or stat.S_ISDIR(entry_mode)):
                kind = _kind(entry_mode)
                raise LogError(f"{entry}: expected a regular file in the bag, got {kind}")
        return path, False
    if not stat.S_ISREG(mode):
        raise LogError(f"{path}: expected a regular bag file or a bag directory, got {_kind(mode)}")
    if path.suffix != ".bag":
        raise LogError(
            f"{path}: expected a ROS 1 bag named *.bag, a .db3/.mcap file or a ROS 2 bag directory"
        )
    return path, True


@contextlib.contextmanager
def open_text(source, encoding: str = "utf-8-sig") -> Iterator[tuple[io.TextIOBase, str]]:
    """A text stream of a path or an open file (text or binary), and its name for messages.

    A path must be a regular file; an open file is read from where it stands and is left
    open. ``utf-8-sig`` accepts a leading byte order mark (as spreadsheet programs write).

    Raises:
        LogNotFoundError, LogError: as :func:`regular_file`, or the file cannot be opened.
    """
    if hasattr(source, "read"):
        name = str(getattr(source, "name", "<file>"))
        if isinstance(source, io.TextIOBase) or isinstance(source.read(0), str):
            yield source, name
            return
        stream = io.TextIOWrapper(source, encoding=encoding, newline="")
        try:
            yield stream, name
        finally:
            stream.detach()  # the caller's file stays open
        return
    path = regular_file(source)
    try:
        stream = open(path, newline="", encoding=encoding)  # closed by the with below
    except OSError as error:  # no permission, and the like
        raise LogError(f"{path}: cannot open the log file ({error.strerror})") from None
    with stream:
        yield stream, str(path)


@contextlib.contextmanager
def atomic_output(path: str | os.PathLike) -> Iterator[Path]:
    """A path to write ``path``'s content to (a file or a directory), moved to ``path`` on
    success; on an error the temporary folder is removed and ``path`` is left as it was.

    Raises:
        LogError: the folder ``path`` goes into does not exist or is not writable.
    """
    path = as_path(path, "output file")
    parent = path.parent if str(path.parent) else Path(".")
    try:
        staging = Path(tempfile.mkdtemp(prefix=f".{path.name}-", dir=parent))
    except OSError as error:
        raise LogError(f"{path}: cannot write there ({error.strerror})") from None
    try:
        target = staging / path.name
        yield target
        os.replace(target, path)
    finally:
        shutil.rmtree(staging, ignore_errors=True)
