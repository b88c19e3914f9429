"""``contact_surfaces``: candidate contact points on a model's collision geometry.

Each link's collision meshes (``ndo_pin.contact.geometry``) are sampled area-uniformly
(trimesh, seeded) at eight points per spacing² and thinned to one point per cube of side
``spacing``, so the points lie about ``spacing`` apart. A point of one link inside another
link's mesh at the model's neutral configuration (where the meshes of two links overlap at
a joint) cannot be touched and is dropped. Points are expressed in the frame of the
Pinocchio joint that moves the link; links on the base (joint 0) are left out: a push
there moves no joint.

The sampling is cached per URDF file (path, modification time, spacing) and the result per
model (a digest of the model's frames), never as attributes of the model.
"""

from __future__ import annotations

import functools
import hashlib
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from ndo_pin.contact.geometry import link_meshes
from ndo_pin.contact.source import urdf_source
from ndo_pin.errors import InvalidInputError, ModelError
from ndo_pin.models.source import as_model

__all__ = ["ContactSurfaces", "contact_surfaces", "thin"]

_SEED = 23
_CACHE: dict[tuple, ContactSurfaces] = {}
_CACHE_SIZE = 16


@dataclass(frozen=True, eq=False)
class ContactSurfaces:
    """Candidate contact points of a model, k of them.

    Attributes:
        links: URDF names of the links that carry candidates.
        joint: (k,) int, the Pinocchio joint moving each candidate.
        link: (k,) int, index into ``links``.
        point: (k, 3) [m] in the joint's frame.
        normal: (k, 3) outward unit normals, in the joint's frame.
        spacing: the sampling's spacing [m].
        urdf: the URDF file the geometry came from.
        package_dirs: the folders its ``package://`` URIs were resolved in.
    """

    links: tuple[str, ...]
    joint: np.ndarray
    link: np.ndarray
    point: np.ndarray
    normal: np.ndarray
    spacing: float
    urdf: str
    package_dirs: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        for array in (self.joint, self.link, self.point, self.normal):
            array.flags.writeable = False

    def __len__(self) -> int:
        return len(self.joint)

    def subset(self, index: np.ndarray) -> ContactSurfaces:
        """The candidates ``index`` (same links)."""
        return ContactSurfaces(
            self.links, self.joint[index], self.link[index], self.point[index],
            self.normal[index], self.spacing, self.urdf, self.package_dirs,
        )  # fmt: skip


def thin(point: np.ndarray, spacing: float, group: np.ndarray | None = None) -> np.ndarray:
    """Indices keeping the first point of each cube of side ``spacing`` [m] (per group)."""
    cells = np.floor(np.asarray(point) / spacing).astype(np.int64)
    if group is not None:
        cells = np.column_stack([np.asarray(group, dtype=np.int64), cells])
    _, first = np.unique(cells, axis=0, return_index=True)
    return np.sort(first)


@functools.lru_cache(maxsize=8)
def _sampled(path: str, mtime: float, dirs: tuple[str, ...], spacing: float):
    """{link: (points (n, 3), normals (n, 3)) in the link's frame} and the meshes."""
    import trimesh

    meshes = link_meshes(Path(path), [Path(d) for d in dirs])
    rng = np.random.default_rng(_SEED)
    sampled = {}
    for name, parts in meshes.items():
        points, normals = [], []
        for mesh in parts:
            count = max(int(np.ceil(8.0 * mesh.area / spacing**2)), 8)
            p, face = trimesh.sample.sample_surface(mesh, count, seed=rng)
            points.append(p)
            normals.append(mesh.face_normals[face])
        p, n = np.concatenate(points), np.concatenate(normals)
        keep = thin(p, spacing)
        sampled[name] = (p[keep], n[keep])
    return sampled, meshes


def _digest(model: pin.Model) -> str:
    h = hashlib.sha1(model.name.encode())
    for frame in model.frames:
        h.update(frame.name.encode())
        h.update(np.int64(frame.parentJoint).tobytes())
        h.update(frame.placement.homogeneous.tobytes())
    return h.hexdigest()


def _buried(model: pin.Model, link_frames: dict[str, int], sampled, meshes) -> dict:
    """{link: (n,) bool} the points inside another link's mesh at the neutral position."""
    data = model.createData()
    pin.framesForwardKinematics(model, data, pin.neutral(model))
    poses = {name: data.oMf[f].homogeneous for name, f in link_frames.items()}
    inside = {}
    for name, (p, _) in sampled.items():
        world = p @ poses[name][:3, :3].T + poses[name][:3, 3]
        hit = np.zeros(len(p), dtype=bool)
        for other, parts in meshes.items():
            if other == name or other not in poses:
                continue
            pose = poses[other]
            local = (world - pose[:3, 3]) @ pose[:3, :3]
            for mesh in parts:
                near = np.all((local > mesh.bounds[0]) & (local < mesh.bounds[1]), axis=1)
                if near.any() and mesh.is_watertight:
                    hit[near] |= mesh.contains(local[near])
        inside[name] = hit
    return inside


def contact_surfaces(
    model: pin.Model | str | os.PathLike,
    *,
    urdf: str | os.PathLike | None = None,
    package_dirs: Sequence[str | os.PathLike] | None = None,
    spacing: float = 0.01,
) -> ContactSurfaces:
    """Candidate contact points with outward normals on a model's collision geometry.

    Args:
        model: a ``pinocchio.Model`` (its URDF found from its name, see
            ``ndo_pin.contact.source``, unless ``urdf`` is given), a robot name or a URDF path.
        urdf: the URDF file whose ``<collision>`` elements to sample (overrides the model's).
        package_dirs: folders holding the packages of ``package://`` mesh URIs.
        spacing: distance between neighbouring candidates [m], in [0.002, 0.1].

    Returns:
        The candidates, in the joints' frames (cached: the same object for the same model).

    Raises:
        InvalidInputError: a spacing outside [0.002, 0.1] m.
        ModelError: no URDF known for the model, no collision geometry on a moving link, or
            a link with collision geometry that the model lacks.
        UrdfError: a mesh that does not resolve or cannot be read (names link and URI).
    """
    if not (isinstance(spacing, int | float) and 0.002 <= spacing <= 0.1):
        raise InvalidInputError(f"expected spacing in [0.002, 0.1] m, got {spacing!r}")
    path, dirs = urdf_source(model, urdf, package_dirs)
    built = as_model(model)
    key = (str(path.resolve()), dirs, float(spacing), _digest(built))
    if key in _CACHE:
        return _CACHE[key]
    sampled, meshes = _sampled(
        key[0], path.stat().st_mtime, tuple(str(d) for d in dirs), float(spacing)
    )
    frames = {}
    for name in sampled:
        frame = built.getFrameId(name, pin.FrameType.BODY)
        if frame >= len(built.frames):
            raise ModelError(
                f"{path}: link '{name}' has collision geometry but is no body frame of the"
                f" model {built.name!r}: expected the model built from this URDF"
            )
        frames[name] = frame
    buried = _buried(built, frames, sampled, meshes)
    links, joint, link, point, normal = [], [], [], [], []
    for name, (p, n) in sampled.items():
        frame = built.frames[frames[name]]
        if frame.parentJoint == 0:
            continue
        keep = ~buried[name]
        rotation, translation = frame.placement.rotation, frame.placement.translation
        links.append(name)
        point.append(p[keep] @ rotation.T + translation)
        normal.append(n[keep] @ rotation.T)
        joint.append(np.full(int(keep.sum()), frame.parentJoint))
        link.append(np.full(int(keep.sum()), len(links) - 1))
    if not links:
        raise ModelError(f"{path}: expected collision geometry on a moving link, found none")
    surfaces = ContactSurfaces(
        tuple(links), np.concatenate(joint), np.concatenate(link), np.concatenate(point),
        np.concatenate(normal), float(spacing), str(path), tuple(str(d) for d in dirs),
    )  # fmt: skip
    if len(_CACHE) >= _CACHE_SIZE:
        _CACHE.pop(next(iter(_CACHE)))
    _CACHE[key] = surfaces
    return surfaces
