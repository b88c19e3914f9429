"""contacts.csv: one row per contact event, as ``estimate --contacts`` and ``live`` write it.

Columns (``COLUMNS``): start, end [s]; joint (the most distal joint the event loads, by name);
peak (f̂ − tare on that joint at the event's peak [N·m]); link (the URDF link it was
localized on, empty if not localized or beyond point localization); x, y, z (the point,
world frame [m]); fx, fy, fz (the force there at the residual's peak, world frame [N]);
misfit (χ of the best candidate); spread (the consistent candidates' largest distance from
the point [m]). Unlocalized events leave link empty and the numbers ``nan``. Numbers are
written with ``repr`` (every bit); ``read_contacts_csv`` reads the file back.
"""

from __future__ import annotations

import csv
import math
import os
from collections.abc import Iterable
from pathlib import Path
from typing import NamedTuple

import numpy as np

from ndo_pin.errors import InvalidInputError
from ndo_pin.residual.event import Contact

__all__ = ["COLUMNS", "ContactRow", "read_contacts_csv", "write_contacts_csv"]

COLUMNS = ("start [s]", "end [s]", "joint", "peak [N·m]", "link", "x [m]", "y [m]", "z [m]",
           "fx [N]", "fy [N]", "fz [N]", "misfit", "spread [m]")  # fmt: skip
"""The header of contacts.csv."""


class ContactRow(NamedTuple):
    """One row of contacts.csv (module docstring for the units).

    Attributes:
        start, end: [s]. joint: its name. peak: [N·m]. link: URDF name or None.
        point: world frame [m], (3,). force: world frame [N], (3,). misfit: χ.
        spread: [m].
    """

    start: float
    end: float
    joint: str
    peak: float
    link: str | None
    point: np.ndarray
    force: np.ndarray
    misfit: float
    spread: float


def _number(value: float) -> str:
    value = float(value)
    return repr(value) if math.isfinite(value) else "nan"


def write_contacts_csv(path: str | os.PathLike, contacts: Iterable[Contact]) -> Path:
    """Write ``contacts`` (``Contact``s, localized or not) to ``path``; return the path."""
    path = Path(path)
    with open(path, "w", encoding="utf-8", newline="") as stream:
        writer = csv.writer(stream, lineterminator="\n")
        writer.writerow(COLUMNS)
        for c in contacts:
            numbers = [*np.asarray(c.point, float), *np.asarray(c.force, float)]
            writer.writerow([
                _number(c.start), _number(c.end), c.joint_name, _number(c.peak[c.joint]),
                c.link or "", *(_number(v) for v in numbers), _number(c.misfit),
                _number(c.spread),
            ])  # fmt: skip
    return path


def read_contacts_csv(path: str | os.PathLike) -> list[ContactRow]:
    """The rows of a contacts.csv (``write_contacts_csv``'s layout).

    Raises:
        InvalidInputError: another header, or a row that is not numbers where numbers go
            (the message names the file, the row and the column).
    """
    path = Path(path)
    with open(path, encoding="utf-8", newline="") as stream:
        rows = list(csv.reader(stream))
    if not rows or tuple(rows[0]) != COLUMNS:
        got = rows[0] if rows else "an empty file"
        raise InvalidInputError(f"{path}: expected the header {list(COLUMNS)}, got {got}")
    out = []
    for number, row in enumerate(rows[1:], start=2):
        if len(row) != len(COLUMNS):
            raise InvalidInputError(
                f"{path}: row {number}: expected {len(COLUMNS)} values, got {len(row)}"
            )
        values = []
        for column, text in zip(COLUMNS, row, strict=True):
            if column in ("joint", "link"):
                values.append(text)
                continue
            try:
                values.append(float(text))
            except ValueError:
                raise InvalidInputError(
                    f"{path}: row {number}, column {column!r}: expected a number, got {text!r}"
                ) from None
        start, end, joint, peak, link, x, y, z, fx, fy, fz, misfit, spread = values
        out.append(ContactRow(start, end, joint, peak, link or None, np.array([x, y, z]),
                              np.array([fx, fy, fz]), misfit, spread))  # fmt: skip
    return out
