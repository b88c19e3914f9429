"""Mesh URIs of a URDF resolved as Pinocchio's ``package_dirs`` resolves them.

``package://pkg/path`` is looked up as ``<dir>/pkg/path`` in each package directory, then
in ``ROS_PACKAGE_PATH``; ``file://`` is an absolute path; any other URI is relative to the
URDF's folder (then to each package directory).
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from pathlib import Path

from ndo_pin.errors import UrdfError

__all__ = ["resolve_meshes", "resolve_uri"]


def _candidates(uri: str, folder: Path, dirs: list[Path]) -> list[Path]:
    for scheme in ("package://", "model://"):
        if uri.startswith(scheme):
            rest = uri[len(scheme) :]
            return [d / rest for d in dirs]
    if uri.startswith("file://"):
        return [Path(uri[len("file://") :])]
    relative = Path(uri)
    if relative.is_absolute():
        return [relative]
    return [folder / relative] + [d / relative for d in dirs]


def resolve_uri(uri: str, path: Path, package_dirs: Sequence[str | os.PathLike]) -> Path | None:
    """One mesh URI of the URDF ``path`` resolved to an existing file, or None: the rules
    above, ``ROS_PACKAGE_PATH`` last."""
    dirs = [Path(d) for d in package_dirs]
    dirs += [Path(d) for d in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep) if d]
    return next((c for c in _candidates(uri, path.parent, dirs) if c.is_file()), None)


def resolve_meshes(
    root: ET.Element, path: Path, package_dirs: Sequence[str | os.PathLike]
) -> dict[str, Path]:
    """Every ``<mesh filename>`` of the robot's links, resolved to an existing file.

    Args:
        root: the ``<robot>`` element.
        path: the URDF file (relative URIs start from its folder).
        package_dirs: folders that contain the packages named by ``package://`` URIs.

    Returns:
        {URI: file}.

    Raises:
        UrdfError: some URIs resolve to no file (the message lists them and where it looked).
    """
    if isinstance(package_dirs, str | os.PathLike):
        package_dirs = [package_dirs]
    dirs = [Path(d) for d in package_dirs]
    dirs += [Path(d) for d in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep) if d]
    found, missing = {}, []
    for link in root.findall("link"):
        for mesh in link.iterfind("./*/geometry/mesh"):
            uri = mesh.get("filename") or ""
            if uri in found:
                continue
            hit = next((c for c in _candidates(uri, path.parent, dirs) if c.is_file()), None)
            if hit is None:
                missing.append(f"{uri!r} (link '{link.get('name')}')")
            else:
                found[uri] = hit
    if missing:
        shown = ", ".join(missing[:5]) + (
            f" and {len(missing) - 5} more" if len(missing) > 5 else ""
        )
        raise UrdfError(
            f"{path}: expected every mesh to resolve with package_dirs"
            f" {[str(d) for d in dirs]}, but these resolve to no file: {shown}"
        )
    return found
