"""The Franka FR3 drawn with its meshes, for a model that has none of its own.

franky's ``model_urdf`` has the FR3's kinematics but no ``<visual>`` elements, so it was
drawn as a stick figure; :func:`fr3_visual` draws such a model with the meshes franky-sim
ships (``ndo_pin.models.fr3``) when its joints are placed as the FR3's, whatever their names.

franky-sim's visual meshes weigh 59 MB (OBJ, one file per material of MuJoCo Menagerie's
``fr3.xml``; the URDF's Collada files 40 MB), and a page embeds every mesh it draws (37 MB
for a replay). So the parts of ``fr3.xml`` (each a mesh with its material's colour, on a
body whose frame is the URDF link's) are decimated to a twentieth of their triangles (at
least ``_LEAST`` each; quadric decimation, ``fast-simplification`` through trimesh: 456 k
→ 28 k triangles) and cached as OBJ with vertex normals (smooth shading) under
``$XDG_CACHE_HOME/ndo_pin/fr3`` (or ``~/.cache``): a replay page of 5.6 MB, the first one
taking about 10 s more to decimate. Without ``fast-simplification`` the URDF's full Collada
meshes are drawn.
"""

from __future__ import annotations

import functools
import importlib.util
import os
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin

from ndo_pin.models.fr3 import FR3_FINGERS, fr3_urdf, same_kinematics
from ndo_pin.viz.geometry import VisualRobot, locked_visual

__all__ = ["cache_folder", "fr3_visual"]

_SHARE = 20  # keep one triangle in this many
_LEAST = 200  # triangles a part keeps at least
_FRAMES = {"hand": "fr3_hand", "left_finger": "fr3_leftfinger", "right_finger": "fr3_rightfinger"}


def cache_folder() -> Path:
    """Where the decimated meshes are kept: ``$XDG_CACHE_HOME/ndo_pin/fr3`` (``~/.cache``)."""
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "ndo_pin" / "fr3"


def _parts(xml: Path) -> list[tuple[str, Path, np.ndarray]]:
    """(body, OBJ file, rgba) of every visual geom of franky-sim's fr3.xml."""
    root = ET.parse(xml).getroot()
    folder = xml.parent / "meshes"
    colors = {m.get("name"): np.array(m.get("rgba").split(), dtype=float)
              for m in root.iter("material")}  # fmt: skip
    files = {m.get("name"): folder / m.get("file") for m in root.iter("mesh")}
    found = []
    for body in root.iter("body"):
        for geom in body.findall("geom"):
            if geom.get("class") == "visual" and geom.get("mesh") in files:
                rgba = colors.get(geom.get("material"), np.array([0.8, 0.8, 0.8, 1.0]))
                found.append((body.get("name"), files[geom.get("mesh")], rgba))
    return found


def _decimated(source: Path) -> Path:
    import trimesh

    target = cache_folder() / f"{source.stem}_{_SHARE}.obj"
    if target.is_file():
        return target
    mesh = trimesh.load(source, force="mesh")
    mesh.merge_vertices(merge_tex=True, merge_norm=True)  # OBJ splits them at every seam
    count = max(len(mesh.faces) // _SHARE, _LEAST)
    if count < len(mesh.faces):
        mesh = mesh.simplify_quadric_decimation(face_count=count)
    target.parent.mkdir(parents=True, exist_ok=True)
    partial = target.with_suffix(f".{os.getpid()}.tmp")
    mesh.export(
        partial, file_type="obj", include_normals=True, include_texture=False, digits=5
    )  # vertex normals: smooth shading at a twentieth of the triangles
    os.replace(partial, target)  # another process may write the same file meanwhile
    return target


def _light(model: pin.Model, xml: Path) -> pin.GeometryModel:
    """The parts of ``xml``, decimated, on ``model`` (the FR3, fingers locked)."""
    import coal
    import trimesh

    geometry = pin.GeometryModel()
    for index, (body, source, rgba) in enumerate(_parts(xml)):
        frame = model.frames[model.getFrameId(_FRAMES.get(body, body), pin.FrameType.BODY)]
        path = _decimated(source)
        mesh = trimesh.load(path, force="mesh", process=False)
        shape = coal.BVHModelOBBRSS()
        shape.beginModel(len(mesh.faces), len(mesh.vertices))
        shape.addVertices(np.asarray(mesh.vertices, dtype=float))
        shape.addTriangles(np.asarray(mesh.faces, dtype=np.int64))
        shape.endModel()
        obj = pin.GeometryObject(f"{body}_{index}", frame.parentJoint, frame.placement, shape)
        obj.meshPath, obj.meshColor = str(path), rgba
        geometry.addGeometryObject(obj)
    return geometry


@functools.lru_cache(maxsize=1)
def _fr3(path: str) -> VisualRobot:
    from ndo_pin.models.fr3 import load_fr3
    from ndo_pin.models.loading import load_model

    xml = Path(path).parent / "fr3.xml"
    if importlib.util.find_spec("fast_simplification") is not None and xml.is_file():
        model = load_fr3()
        return VisualRobot(model, _light(model, xml), "fr3")
    model = load_model(path)
    folder = str(Path(path).parent)
    visual = pin.buildGeomFromUrdf(model, path, pin.GeometryType.VISUAL, package_dirs=[folder])
    return locked_visual(VisualRobot(model, visual, "fr3"), FR3_FINGERS)


def fr3_visual(model: pin.Model) -> VisualRobot | None:
    """``model`` with the FR3's meshes, or None: franky-sim is not installed, or ``model``
    is not placed joint for joint as the FR3 (``same_kinematics``)."""
    path = fr3_urdf()
    if path is None or model.njoints != 8:
        return None
    fr3 = _fr3(str(path))
    if not same_kinematics(fr3.model, model):
        return None
    return VisualRobot(model, fr3.visual_model, model.name or "fr3")
