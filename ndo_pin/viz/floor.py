"""The floor grid: meshcat's ``/Grid`` redrawn as flat triangles in the plane z = 0.

meshcat's own grid is a ``THREE.GridHelper`` of 20 m lines. When a line runs behind the
camera (any oblique view from inside that 20 m square, i.e. every view of an arm), it is
drawn in the wrong place (seen in headless Chromium's software WebGL, which the README's
screenshot and the browser tests use; top and side views are right): the grid then floats
above the robot's base as a tilted sliver instead of lying under it. Triangles crossing the
camera plane are drawn correctly, so the grid is one mesh of thin quads instead
(``tests/test_viz_browser.py::test_the_floor_grid_lies_at_z_zero``).
"""

from __future__ import annotations

import meshcat.geometry as mg
import numpy as np

from ndo_pin.errors import InvalidInputError

__all__ = ["FLOOR_COLOR", "floor_mesh", "floor_object"]

FLOOR_COLOR = 0x9AA0A8
_HALF_SIZE = 5.0  # [m]: the grid spans [-5, 5] m in x and y
_SPACING = 0.5  # [m]: as meshcat's grid
_HALF_WIDTH = 0.003  # [m]: a line is 6 mm wide (about 1.5 px at 3 m in a 1000 px window)
_DROP = 1e-3  # [m]: below z = 0 so that faces lying on the floor do not flicker with it


def floor_mesh(
    half_size: float = _HALF_SIZE, spacing: float = _SPACING, half_width: float = _HALF_WIDTH
) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (4·2K, 3) [m] and triangles (2·2K, 3) of a square grid of K lines per axis.

    Lines run along x at y = k·spacing and along y at x = k·spacing, |k·spacing| ≤ half_size,
    each a quad of width 2·half_width lying 1 mm below z = 0.

    Raises:
        InvalidInputError: sizes that are not positive and finite, or lines wider than the
            spacing.
    """
    sizes = np.array([half_size, spacing, half_width], dtype=float)
    if not (np.all(np.isfinite(sizes)) and np.all(sizes > 0.0) and 2 * half_width < spacing):
        raise InvalidInputError(
            "expected half_size, spacing > 0 and 0 < half_width < spacing / 2 [m], got"
            f" {half_size!r}, {spacing!r}, {half_width!r}"
        )
    count = int(np.floor(half_size / spacing + 1e-9))
    offsets = spacing * np.arange(-count, count + 1)
    ends, sides = np.array([-1.0, 1.0, 1.0, -1.0]) * half_size, np.array([-1, -1, 1, 1.0])
    quads = []
    for k in offsets:
        across = k + half_width * sides
        quads.append(np.column_stack([ends, across, np.full(4, -_DROP)]))  # along x
        quads.append(np.column_stack([across, ends, np.full(4, -_DROP)]))  # along y
    vertices = np.concatenate(quads)
    first = 4 * np.arange(len(quads))[:, None]
    faces = np.concatenate([first + np.array([0, 1, 2]), first + np.array([0, 2, 3])])
    return vertices, faces.astype(np.int64)


def floor_object() -> tuple[mg.TriangularMeshGeometry, mg.MeshBasicMaterial]:
    """Geometry and material for ``viewer["/Grid"].set_object(...)`` (unlit, both sides)."""
    vertices, faces = floor_mesh()
    material = mg.MeshBasicMaterial(color=FLOOR_COLOR, side=2)  # THREE.DoubleSide
    return mg.TriangularMeshGeometry(vertices, faces), material
