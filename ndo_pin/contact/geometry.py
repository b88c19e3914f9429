"""The collision geometry of a URDF's links as triangle meshes in each link's frame.

Every ``<collision>`` of a link: a ``<mesh>`` (any format trimesh reads, with its ``scale``),
a ``<box>``, ``<cylinder>``, ``<sphere>`` or ``<capsule>``, placed by its ``<origin>``. The
meshes are read as they are: collision meshes are closed and wound outwards (trimesh's face
normals then point out of the link), as the Panda's and the FR3's are.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ndo_pin.errors import UrdfError
from ndo_pin.models.meshes import resolve_uri
from ndo_pin.models.urdf_tree import read_urdf

__all__ = ["link_meshes"]


def _numbers(text: str | None, count: int, default: float, where: str) -> np.ndarray:
    if text is None:
        return np.full(count, default)
    try:
        values = np.array([float(x) for x in text.split()])
    except ValueError:
        values = np.zeros(0)
    if values.shape != (count,) or not np.all(np.isfinite(values)):
        raise UrdfError(f"{where}: expected {count} finite numbers, got {text!r}")
    return values


def _origin(element: ET.Element, where: str) -> np.ndarray:
    """The 4×4 pose of an ``<origin xyz rpy>`` (identity when absent)."""
    import pinocchio as pin

    origin = element.find("origin")
    xyz = _numbers(None if origin is None else origin.get("xyz"), 3, 0.0, where)
    rpy = _numbers(None if origin is None else origin.get("rpy"), 3, 0.0, where)
    pose = np.eye(4)
    pose[:3, :3] = pin.rpy.rpyToMatrix(*rpy)
    pose[:3, 3] = xyz
    return pose


def _primitive(shape: ET.Element, where: str):
    import trimesh

    def size(name: str) -> float:
        value = _numbers(shape.get(name), 1, 0.0, f"{where} {shape.tag} {name}")[0]
        if value <= 0:
            raise UrdfError(f"{where}: expected a positive {shape.tag} {name}, got {value!r}")
        return float(value)

    if shape.tag == "box":
        sides = _numbers(shape.get("size"), 3, 0.0, f"{where} box size")
        if np.any(sides <= 0):
            raise UrdfError(f"{where}: expected a positive box size, got {shape.get('size')!r}")
        return trimesh.creation.box(extents=sides)
    if shape.tag == "sphere":
        return trimesh.creation.icosphere(subdivisions=3, radius=size("radius"))
    if shape.tag == "cylinder":
        return trimesh.creation.cylinder(radius=size("radius"), height=size("length"), sections=48)
    return trimesh.creation.capsule(height=size("length"), radius=size("radius"), count=[24, 24])


def _mesh(shape: ET.Element, path: Path, package_dirs: Sequence[Path], where: str):
    import trimesh

    uri = shape.get("filename") or ""
    found = resolve_uri(uri, path, package_dirs)
    if found is None:
        raise UrdfError(
            f"{path}: expected the collision mesh {uri!r} of {where} to resolve with"
            f" package_dirs {[str(d) for d in package_dirs]}, but it resolves to no file"
        )
    try:
        mesh = trimesh.load(found, force="mesh")
    except Exception as exc:  # trimesh raises ValueError, KeyError, IndexError... by format
        raise UrdfError(f"{found}: the collision mesh of {where} cannot be read: {exc}") from None
    if len(mesh.faces) == 0:
        raise UrdfError(f"{found}: the collision mesh of {where} has no triangles")
    scale = _numbers(shape.get("scale"), 3, 1.0, f"{where} mesh scale")
    mesh.apply_scale(scale)
    return mesh


def link_meshes(path: Path, package_dirs: Sequence[Path]) -> dict[str, list]:
    """{link name: [trimesh.Trimesh in the link's frame]} for the links with collisions.

    Raises:
        UrdfError: a mesh that does not resolve or cannot be read, a bad size or origin (the
            message names the link and the URI).
    """
    root = read_urdf(path)
    found: dict[str, list] = {}
    for link in root.findall("link"):
        name = link.get("name") or ""
        for number, collision in enumerate(link.findall("collision")):
            where = f"link '{name}' (collision {number})"
            geometry = collision.find("geometry")
            shape = None if geometry is None else next(iter(geometry), None)
            if shape is None:
                raise UrdfError(f"{path}: expected a <geometry> shape in {where}")
            if shape.tag == "mesh":
                mesh = _mesh(shape, path, package_dirs, where)
            elif shape.tag in ("box", "sphere", "cylinder", "capsule"):
                mesh = _primitive(shape, f"{path}: {where}")
            else:
                raise UrdfError(f"{path}: expected mesh, box, sphere, cylinder or capsule in"
                                f" {where}, got <{shape.tag}>")  # fmt: skip
            mesh.apply_transform(_origin(collision, f"{path}: {where} origin"))
            found.setdefault(name, []).append(mesh)
    return found
