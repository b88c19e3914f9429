"""The links' ``<inertial>`` elements read the way urdfdom reads them, and the built model
checked against them.

urdfdom (the parser inside Pinocchio) converts a number with a C++ stream in the classic
locale and requires the whole text to be consumed: leading blanks are skipped, anything
after the number fails (``" 2.0 "``, ``"1_000"``, ``"1,0"``), as do ``nan``, ``inf``, hex,
an empty value and values outside the double range. A failed ``<inertial>`` does not stop
urdfdom: it prints a warning and the link becomes massless. :func:`read_inertials` refuses
every such value naming the link and the value, and :func:`check_against_file` compares what
Pinocchio built with what the file says, so no other parser difference can pass silently.
"""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from ndo_pin.errors import UrdfError

__all__ = ["LinkInertial", "check_against_file", "read_inertials", "urdf_number"]

# What ``std::istream >> double`` accepts: optional leading blanks, sign, digits with an
# optional point, an optional exponent, and nothing after it.
_NUMBER = re.compile(r"[ \t\n\v\f\r]*[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?", re.ASCII)
_INERTIA_KEYS = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
_MATCH_RTOL = 1e-9


class LinkInertial(NamedTuple):
    """A link's inertial as the file states it.

    Attributes:
        mass: [kg].
        inertia: about the centre of mass, in the link frame [kg·m²], (3, 3).
        spatial: the 6×6 spatial inertia about the link frame's origin (Pinocchio's
            [linear; angular] order), or None when a value is not finite.
    """

    mass: float
    inertia: np.ndarray
    spatial: np.ndarray | None


def urdf_number(text: str | None) -> float | None:
    """``text`` as urdfdom converts it, or None where urdfdom fails."""
    if text is None or not _NUMBER.fullmatch(text):
        return None
    value = float(text)
    mantissa = re.split(r"[eE]", text)[0]
    if math.isinf(value) or (value == 0.0 and re.search(r"[1-9]", mantissa)):
        return None  # beyond the double range either way: the stream sets failbit
    return value


def _numbers(text: str | None, count: int, where: str, attribute: str) -> list[float]:
    if count == 1:
        pieces = [text]
    else:  # urdfdom splits vectors on spaces and skips empty pieces
        pieces = [p for p in (text or "").split(" ") if p != ""]
    values = [urdf_number(p) for p in pieces]
    if len(values) != count or any(v is None for v in values):
        expected = "a number" if count == 1 else f"{count} numbers separated by spaces"
        raise UrdfError(
            f"{where}: expected {attribute} as {expected} that urdfdom can read, got {text!r}"
            " (it would make the link massless)"
        )
    return values  # type: ignore[return-value]


def _link_inertial(link: ET.Element, where: str) -> LinkInertial | None:
    inertial = link.find("inertial")
    if inertial is None:
        return None
    origin = inertial.find("origin")
    xyz, rpy = np.zeros(3), np.zeros(3)
    if origin is not None:
        if origin.get("xyz") is not None:
            xyz = np.array(_numbers(origin.get("xyz"), 3, where, "<origin xyz>"))
        if origin.get("rpy") is not None:
            rpy = np.array(_numbers(origin.get("rpy"), 3, where, "<origin rpy>"))
    mass_el = inertial.find("mass")
    if mass_el is None:
        raise UrdfError(f"{where}: expected a <mass> element in <inertial>, got none")
    mass = _numbers(mass_el.get("value"), 1, where, "<mass value>")[0]
    inertia_el = inertial.find("inertia")
    if inertia_el is None:
        raise UrdfError(f"{where}: expected an <inertia> element in <inertial>, got none")
    ixx, ixy, ixz, iyy, iyz, izz = (
        _numbers(inertia_el.get(key), 1, where, f"<inertia {key}>")[0] for key in _INERTIA_KEYS
    )
    local = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    rotation = pin.rpy.rpyToMatrix(*rpy)
    with np.errstate(all="ignore"):
        inertia = rotation @ local @ rotation.T
    spatial = _spatial(mass, xyz, inertia) if _finite(mass, xyz, inertia) else None
    return LinkInertial(mass, inertia, spatial)


def _finite(*values) -> bool:
    return all(np.all(np.isfinite(v)) for v in values)


def _spatial(mass: float, com: np.ndarray, inertia: np.ndarray) -> np.ndarray | None:
    """The 6×6 spatial inertia about the origin (built by hand: ``pin.Inertia`` refuses
    the impossible inertias this module must still be able to compare)."""
    cross = pin.skew(com)
    with np.errstate(all="ignore"):
        matrix = np.block(
            [[mass * np.eye(3), -mass * cross], [mass * cross, inertia - mass * cross @ cross]]
        )
    return matrix if np.all(np.isfinite(matrix)) else None


def read_inertials(root: ET.Element, path: str | Path) -> dict[str, LinkInertial]:
    """Every top-level link's inertial, strictly parsed.

    Returns:
        {link name: LinkInertial} for the links that have an ``<inertial>``.

    Raises:
        UrdfError: a value urdfdom cannot read, or a missing ``<mass>``/``<inertia>``; the
            message names the file, the link, the attribute and the value.
    """
    found = {}
    for link in root.findall("link"):
        name = link.get("name")
        value = _link_inertial(link, f"{path}: link '{name}' <inertial>")
        if value is not None:
            found[name] = value
    return found


def check_against_file(model: pin.Model, inertials: dict[str, LinkInertial], path) -> None:
    """Check that every body of ``model`` carries the inertia its links have in the file.

    Pinocchio lumps the links welded by fixed joints into the body of their moving joint;
    the expected body inertia is the sum of those links' inertias, each moved to the joint
    frame by its link frame's placement.

    Raises:
        UrdfError: a body's mass or inertia differs from the file's; the message names the
            links, the file's mass and the model's.
    """
    expected = [np.zeros((6, 6)) for _ in range(model.njoints)]
    members: list[list[str]] = [[] for _ in range(model.njoints)]
    for frame in model.frames:
        if frame.type != pin.FrameType.BODY or frame.name not in inertials:
            continue
        link = inertials[frame.name]
        if link.spatial is None:
            continue  # non-finite values: judged (and refused) by the validation
        # In the joint frame: Xᵀ I X with X the motion transform from joint to link frame.
        motion = frame.placement.inverse().toActionMatrix()
        expected[frame.parentJoint] += motion.T @ link.spatial @ motion
        members[frame.parentJoint].append(frame.name)
    for j in range(1, model.njoints):
        built, b = model.inertias[j], expected[j]
        a = built.matrix()
        scale = max(float(np.abs(b).max()), float(np.abs(a).max()), 1e-300)
        if np.abs(a - b).max() > _MATCH_RTOL * scale:
            links = ", ".join(f"'{n}'" for n in members[j]) or "none"
            raise UrdfError(
                f"{path}: the model Pinocchio built does not match the file: the body of joint"
                f" '{model.names[j]}' (links {links}) has mass {built.mass:.9g} kg in the model"
                f" and {b[0, 0]:.9g} kg in the file; urdfdom read a value differently"
            )
