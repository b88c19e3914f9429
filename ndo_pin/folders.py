"""Output folders checked before the work that fills them: one message format everywhere."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from ndo_pin.errors import InvalidInputError

__all__ = ["output_folder"]


def output_folder(path: str | os.PathLike, name: str = "output folder") -> Path:
    """``path`` as a folder that exists and can be written to, created if missing.

    Meant to run before any long computation, so that a bad path fails in a second rather
    than after the work: refuses an empty path, a path that is a file or lies under a file,
    and a folder in which a file cannot be created (read-only, no permission).

    Args:
        path: the folder.
        name: what the folder is, for the message (e.g. ``"--out"``).

    Returns:
        The folder as a ``Path``.

    Raises:
        InvalidInputError: the folder cannot be used; the message says why.
    """
    text = os.fspath(path) if isinstance(path, (str, os.PathLike)) else None
    if not isinstance(text, str) or not text.strip():
        raise InvalidInputError(f"expected {name} as a folder path, got {path!r}")
    folder = Path(text)
    if folder.exists() and not folder.is_dir():
        raise InvalidInputError(f"expected {name} to be a folder, but {folder} is a file")
    for parent in folder.parents:
        if parent.exists():
            if not parent.is_dir():
                raise InvalidInputError(
                    f"expected {name} to be a folder, but {folder} lies under the file {parent}"
                )
            break
    try:
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError as exc:
        raise InvalidInputError(
            f"expected {name} to be a folder that can be written to; {folder} cannot"
            f" ({exc.strerror})"
        ) from None
    return folder
