"""Processes as Linux's /proc shows them: a test's check that what it started has ended."""

from __future__ import annotations

import time
from pathlib import Path


def _stats() -> list[tuple[int, list[str]]]:
    """(pid, the fields of /proc/<pid>/stat after the command's name) of every process."""
    found = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                found.append((int(entry.name), _fields(int(entry.name))))
            except OSError:  # it ended meanwhile
                continue
    return found


def _fields(pid: int) -> list[str]:
    # the name is in parentheses and may hold spaces: split after its closing one
    return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()


def children(pid: int) -> list[int]:
    """The PIDs whose parent is ``pid``."""
    return [child for child, fields in _stats() if int(fields[1]) == pid]


def group(pgid: int) -> list[int]:
    """The PIDs of the live (not zombie) processes of process group ``pgid``."""
    return [pid for pid, fields in _stats() if int(fields[2]) == pgid and fields[0] != "Z"]


def gone(pid: int, within: float = 10.0) -> bool:
    """Whether process ``pid`` ends within ``within`` seconds (a zombie counts as gone: it
    has ended, only its parent has not yet reaped it)."""
    deadline = time.monotonic() + within
    while True:
        try:
            if _fields(pid)[0] == "Z":
                return True
        except OSError:
            return True
        if time.monotonic() >= deadline:
            return False
        time.sleep(0.05)
