"""Animated force arrows: a shaft and a cone per series, keyed from origins and vectors.

An arrow is two meshcat nodes: ``<node>/shaft``, a unit-length rod along +z scaled in z to
the arrow's length, and ``<node>/head``, a cone placed at the shaft's end. Both are turned
onto the vector at every key frame, so one mesh pair serves the whole animation. The
default scale is a round one, 1 cm per 1, 2 or 5 × 10ᵏ units, that draws the longest vector
at most 0.4 m long: the page's legend states it (``arrow_scale_text``).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping

import meshcat.animation as mca
import meshcat.geometry as mg
import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from ndo_pin.errors import InvalidInputError
from ndo_pin.viz.shapes import arrow_head_mesh, as_points, color_int, node_name, tube_mesh

__all__ = [
    "add_arrow_frames",
    "arrow_scale_text",
    "arrow_transforms",
    "create_arrow",
    "draw_arrows",
    "place_arrow",
    "round_scale",
]

_Z = np.array([0.0, 0.0, 1.0])
_LONGEST = 0.4  # [m]: default drawn length of the longest vector
_HEAD_LENGTH = 0.08  # [m]
_HEAD_RADIUS = 0.04  # [m]
_SHAFT_RADIUS = 0.014  # [m]: the last series; earlier ones are wider (see draw_arrows)
_WIDER = 0.8  # each earlier series is this much of the base radius wider [–]
_SEE_THROUGH = 0.4  # opacity of all but the last series [–]


def round_scale(longest: float) -> float:
    """The drawn length per unit [m per unit] of the default scale: 1 cm per a round number
    of units (1, 2 or 5 × 10ᵏ), the longest vector ``longest`` drawn at most 0.4 m."""
    if not longest > 0.0:
        return 1.0
    per_cm = 0.01 * longest / _LONGEST  # units per cm at exactly 0.4 m
    decade = 10.0 ** math.floor(math.log10(per_cm))
    nice = next(m * decade for m in (1.0, 2.0, 5.0, 10.0) if m * decade >= per_cm * (1 - 1e-12))
    return 0.01 / nice


def arrow_scale_text(scale: float, unit: str = "N") -> str:
    """``"arrow length: 1 cm per 5 N"`` for a scale of 0.002 m/N."""
    return f"arrow length: 1 cm per {0.01 / scale:.3g} {unit}"


def _rotation_to(direction: np.ndarray) -> list[float]:
    """Quaternion (x, y, z, w) turning +z onto ``direction`` (a unit vector)."""
    quat = pin.Quaternion.FromTwoVectors(_Z, direction)
    return [quat.x, quat.y, quat.z, quat.w]


def add_arrow_frames(
    animation: mca.Animation,
    root,
    path: str,
    origins: np.ndarray,
    vectors: np.ndarray,
    scale: float,
    head_length: float,
    key_times: np.ndarray,
    fps: float,
) -> None:
    """Key an arrow drawn from ``origins[k]`` along ``scale * vectors[k]`` (K, 3).

    A zero vector leaves a point-sized arrow pointing up.

    Args:
        root: the visualizer the animation belongs to.
        path: the arrow's node (``path/shaft`` and ``path/head`` must exist).
        scale: drawing length per unit of the vector, e.g. [m/N].
        head_length: the cone's length [m]; shorter arrows are drawn without it.
        key_times: time of each key frame [s] (K,).
        fps: the animation's frame rate [Hz].
    """
    for origin, vector, tk in zip(origins, vectors, key_times, strict=True):
        length = float(np.linalg.norm(vector)) * scale
        direction = vector / np.linalg.norm(vector) if length > 1e-9 else _Z
        quat = _rotation_to(direction)
        has_head = length > head_length
        rod = length - head_length if has_head else length
        frame = animation.at_frame(root, tk * fps)
        shaft = frame[f"{path}/shaft"]
        shaft.set_property("position", "vector3", list(origin))
        shaft.set_property("quaternion", "quaternion", quat)
        shaft.set_property("scale", "vector3", [1.0, 1.0, max(rod, 1e-6)])
        head = frame[f"{path}/head"]
        head.set_property("position", "vector3", list(origin + direction * rod))
        head.set_property("quaternion", "quaternion", quat)
        head.set_property("scale", "vector3", [1.0, 1.0, 1.0] if has_head else [1e-6] * 3)


def draw_arrows(
    viewer,
    animation: mca.Animation,
    arrows: Mapping[str, tuple[ArrayLike, ArrayLike]],
    rows: int,
    picked: np.ndarray,
    key_times: np.ndarray,
    fps: float,
    color_of: Callable[[str], str],
    scale: float | None = None,
) -> tuple[dict[str, str], float]:
    """Create one arrow per series under ``arrows/`` and key it at the picked samples.

    Compared vectors (true and estimated force) often coincide, so a series is drawn wider
    and see-through than the one after it: the last is solid and thinnest, and stays visible
    inside the others.

    Args:
        viewer: the ``meshcat.Visualizer`` to draw into.
        animation: where the key frames go.
        arrows: {label: (origins (N, 3) [m], vectors (N, 3), e.g. forces [N])}.
        rows: N, the number of time samples.
        picked: indices of the key-frame samples (K,).
        key_times: their times from the animation's start [s] (K,).
        fps: the animation's frame rate [Hz].
        color_of: label -> "#rrggbb".
        scale: drawn length per unit of the vectors [m/N]; None: :func:`round_scale`.

    Returns:
        ({label: colour used}, the scale drawn [m per unit]).

    Raises:
        InvalidInputError: shapes that are not (N, 3) with N = the number of samples, values
            that are not finite, ``scale`` <= 0.
    """
    checked = {}
    for name, pair in arrows.items():
        if not isinstance(pair, tuple | list) or len(pair) != 2:
            raise InvalidInputError(f"expected arrow {name!r} as (origins, vectors), got {pair!r}")
        origins = as_points(pair[0], f"arrow {name!r} origins", rows=rows)
        vectors = as_points(pair[1], f"arrow {name!r} vectors", rows=rows)
        checked[name] = (origins[picked], vectors[picked])
    longest = max(float(np.linalg.norm(v, axis=1).max()) for _, v in checked.values())
    if scale is None:
        scale = round_scale(longest)
    elif not np.isfinite(scale) or scale <= 0.0:
        raise InvalidInputError(f"expected arrow_scale > 0 [m per unit], got {scale!r}")
    colors = {}
    for index, (name, (origins, vectors)) in enumerate(checked.items()):
        widen = 1.0 + _WIDER * (len(checked) - 1 - index)
        unit_rod = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
        shaft = tube_mesh(unit_rod, _SHAFT_RADIUS * widen, sides=12)
        head = arrow_head_mesh(_HEAD_LENGTH, _HEAD_RADIUS * widen)
        colors[name] = color_of(name)
        last = index == len(checked) - 1
        material = mg.MeshBasicMaterial(
            color=color_int(colors[name]),
            transparent=not last,
            opacity=1.0 if last else _SEE_THROUGH,
        )
        node = f"arrows/{node_name(name)}"
        viewer[f"{node}/shaft"].set_object(mg.TriangularMeshGeometry(*shaft), material)
        viewer[f"{node}/head"].set_object(mg.TriangularMeshGeometry(*head), material)
        add_arrow_frames(
            animation, viewer, node, origins, vectors, scale, _HEAD_LENGTH, key_times, fps
        )
    return colors, scale


def create_arrow(viewer, node: str, color: str) -> None:
    """Create one solid arrow (``node/shaft`` and ``node/head``) for :func:`place_arrow`.

    Args:
        viewer: the ``meshcat.Visualizer`` to draw into.
        node: its path, e.g. ``"arrows/estimate"``.
        color: "#rrggbb".
    """
    unit_rod = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    material = mg.MeshBasicMaterial(color=color_int(color))
    shaft = tube_mesh(unit_rod, _SHAFT_RADIUS, sides=12)
    head = arrow_head_mesh(_HEAD_LENGTH, _HEAD_RADIUS)
    viewer[f"{node}/shaft"].set_object(mg.TriangularMeshGeometry(*shaft), material)
    viewer[f"{node}/head"].set_object(mg.TriangularMeshGeometry(*head), material)


def arrow_transforms(
    origin: np.ndarray, vector: np.ndarray, scale: float
) -> tuple[np.ndarray, np.ndarray]:
    """The 4×4 transforms of an arrow's shaft and head (see :func:`place_arrow`)."""
    length = float(np.linalg.norm(vector)) * scale
    direction = vector / np.linalg.norm(vector) if length > 1e-9 else _Z
    R = pin.Quaternion.FromTwoVectors(_Z, direction).toRotationMatrix()
    has_head = length > _HEAD_LENGTH
    rod = length - _HEAD_LENGTH if has_head else length
    shaft, head = np.eye(4), np.eye(4)
    shaft[:3, :3] = R * np.array([1.0, 1.0, max(rod, 1e-6)])  # scales the local z column
    shaft[:3, 3] = origin
    head[:3, :3] = R if has_head else R * 1e-6
    head[:3, 3] = origin + direction * rod
    return shaft, head


def place_arrow(viewer, node: str, origin: np.ndarray, vector: np.ndarray, scale: float) -> None:
    """Draw the arrow ``node`` from ``origin`` (3,) [m] along ``scale * vector`` (3,) now.

    Two ``set_transform`` commands (the scale is in the matrix), for live views where keying
    an animation is not possible. A zero vector leaves a point-sized arrow, as in
    :func:`add_arrow_frames`.
    """
    shaft, head = arrow_transforms(origin, vector, scale)
    viewer[f"{node}/shaft"].set_transform(shaft)
    viewer[f"{node}/head"].set_transform(head)
