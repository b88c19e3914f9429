"""Argument checks shared by every command: argparse types, the output folder, ``fail``.

The types raise ``argparse.ArgumentTypeError``, which the parser turns into one line
``python -m ndo_pin CMD: error: argument --x: expected ..., got '...'`` and exit status 2.
Checks that need several arguments or the file system run at the start of ``run(args)``
and call :func:`fail`, which the dispatcher prints the same way.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable
from pathlib import Path
from typing import NoReturn

from ndo_pin.errors import InvalidInputError
from ndo_pin.folders import output_folder

__all__ = [
    "fail",
    "float_between",
    "int_between",
    "non_negative_float",
    "output_dir",
    "output_file",
    "planned_output_dir",
    "positive_float",
    "positive_int",
]


def fail(message: str) -> NoReturn:
    """Stop the command: the dispatcher prints ``message`` on one line and exits with 2.

    Args:
        message: what was wrong and what is expected, e.g.
            ``"--out: expected a folder, but x.txt is a file"``.
    """
    raise InvalidInputError(message)


def _number(text: str, kind: type) -> float | int:
    try:
        return kind(text)
    except (TypeError, ValueError):
        noun = "an integer" if kind is int else "a number"
        raise argparse.ArgumentTypeError(f"expected {noun}, got {text!r}") from None


def float_between(low: float, high: float, low_open: bool = False) -> Callable[[str], float]:
    """An argparse type: a finite float in [low, high] (or (low, high] if ``low_open``)."""
    bracket = "(" if low_open else "["

    def parse(text: str) -> float:
        value = float(_number(text, float))
        above = value > low if low_open else value >= low
        if not (math.isfinite(value) and above and value <= high):
            raise argparse.ArgumentTypeError(
                f"expected a finite number in {bracket}{low:g}, {high:g}], got {text!r}"
            )
        return value

    parse.__name__ = "number"  # argparse names the type in its messages
    return parse


def int_between(low: int, high: int) -> Callable[[str], int]:
    """An argparse type: an integer in [low, high]."""

    def parse(text: str) -> int:
        value = int(_number(text, int))
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(
                f"expected an integer from {low} to {high}, got {text!r}"
            )
        return value

    parse.__name__ = "integer"
    return parse


def positive_float(text: str) -> float:
    """An argparse type: a finite float > 0."""
    value = float(_number(text, float))
    if not (math.isfinite(value) and value > 0.0):
        raise argparse.ArgumentTypeError(f"expected a finite number > 0, got {text!r}")
    return value


def non_negative_float(text: str) -> float:
    """An argparse type: a finite float ≥ 0."""
    value = float(_number(text, float))
    if not (math.isfinite(value) and value >= 0.0):
        raise argparse.ArgumentTypeError(f"expected a finite number >= 0, got {text!r}")
    return value


def positive_int(text: str) -> int:
    """An argparse type: an integer ≥ 1."""
    value = int(_number(text, int))
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected an integer >= 1, got {text!r}")
    return value


def output_dir(value: str, option: str = "--out") -> Path:
    """The output folder, created and probed with a temporary file: call it first in ``run``.

    Refuses an empty path, a file, a path under a file and a folder that cannot be written
    (``ndo_pin.folders.output_folder``), through :func:`fail`.

    Args:
        value: the folder given on the command line.
        option: the option's name, for the message.
    """
    try:
        return output_folder(value, option)
    except InvalidInputError as exc:
        fail(str(exc))


def planned_output_dir(value: str, option: str = "--out") -> Path:
    """An output folder checked like :func:`output_dir` but not created: for a command that
    writes only once its work succeeded, so that bad input leaves nothing behind.

    Refuses an empty path, a file, a path under a file and a folder whose nearest existing
    ancestor cannot be written, through :func:`fail`.
    """
    if not value.strip():
        fail(f"expected {option} as a folder path, got {value!r}")
    folder = Path(value)
    existing = next((p for p in (folder, *folder.parents) if p.exists()), Path("."))
    if existing != folder and not existing.is_dir():
        fail(f"expected {option} to be a folder, but {folder} lies under the file {existing}")
    output_dir(str(existing), option)  # exists already: only the file and write checks run
    return folder


def output_file(value: str, option: str = "--out") -> Path:
    """A file to write once the work succeeded: not a folder, in a folder that exists and can be
    written to (probed with a temporary file; nothing is created), through :func:`fail`."""
    path = Path(value)
    if path.is_dir():
        fail(f"{option}: expected a file name, but {path} is a folder")
    if not path.parent.is_dir():
        state = "is a file" if path.parent.exists() else "does not exist"
        fail(f"{option}: expected a file in an existing folder, {path.parent} {state}")
    output_dir(str(path.parent), f"the folder of {option}")
    return path
