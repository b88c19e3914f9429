"""The pusher's ray (ndo_pin.contact.occlusion): a ray that enters the arm, a neighbour's
shell millimetres across it included, hides the point; one that grazes a surface does not."""

from __future__ import annotations

import numpy as np

from ndo_pin.contact.occlusion import BEHIND, NEAR, occluded

CLEAR = 0.03  # [m] the earlier rule looked from here on (the point's own surface before)

SPACING = 0.01  # [m] the candidates' spacing


def _slab(bottom: float, top: float, half: float = 0.05) -> tuple[np.ndarray, np.ndarray]:
    """The two faces of a slab between heights ``bottom`` and ``top`` [m], SPACING apart,
    with outward normals: (points (k, 3), normals (k, 3))."""
    x = np.arange(-half, half + 1e-9, SPACING)
    X, Y = np.meshgrid(x, x)
    grid = np.column_stack([X.ravel(), Y.ravel()])
    faces = [np.column_stack([grid, np.full(len(grid), z)]) for z in (bottom, top)]
    normals = [np.tile([0.0, 0.0, sign], (len(grid), 1)) for sign in (-1.0, 1.0)]
    return np.vstack(faces), np.vstack(normals)


def test_a_shell_across_the_ray_hides_the_point_wherever_it_is_sampled():
    down = np.array([[0.0, 0.0, -1.0]])  # the force: the pusher stands above
    plate, up = _slab(-0.02, 0.0)  # the point's own link: its top face at z = 0
    shell, out = _slab(0.012, 0.032)  # a neighbour 1.2 cm above, 2 cm thick
    assert NEAR < 0.012 < CLEAR
    surface, normal = np.vstack([plate, shell]), np.vstack([up, out])
    for dx in (0.0, 0.3 * SPACING, 0.5 * SPACING):  # on a candidate or between them
        point = np.array([[dx, dx, 0.0]])
        assert occluded(point, down, surface, SPACING, normal).tolist() == [True], dx
    # pushed from below the plate instead (the pusher under it): free
    below = np.array([[0.0, 0.0, -0.02]])
    assert occluded(below, -down, surface, SPACING, normal).tolist() == [False]


def test_a_grazing_ray_and_the_points_own_surface_do_not_hide_it():
    plate, up = _slab(-0.02, 0.0)
    point = np.array([[0.0, 0.0, 0.0]])
    # pushed at 60 degrees from the surface (inside a cone of mu = 0.58): the ray leaves
    slant = np.array([[-np.cos(np.radians(60)), 0.0, -np.sin(np.radians(60))]])
    slant /= np.linalg.norm(slant)
    assert occluded(point, slant, plate, SPACING, up).tolist() == [False]
    # a ray along the top face, BEHIND/2 spacings above it, stays in front of it
    grazing = np.array([[-1.0, 0.0, 0.0]])
    above = np.array([[0.06, 0.0, 0.5 * BEHIND * SPACING]])
    assert occluded(above, grazing, plate, SPACING, up).tolist() == [False]
    # the same ray BEHIND*2 spacings below the face runs inside the slab
    inside = np.array([[0.06, 0.0, -2.0 * BEHIND * SPACING]])
    assert occluded(inside, grazing, plate, SPACING, up).tolist() == [True]
