"""Pushes at points of the arm's surface, for franky-sim: where a person's hand would press.

``surface_pushes`` draws, seeded, for each push a body, a candidate point of that body's
collision surface (``ndo_pin.contact.contact_surfaces``) and a force inside the friction
cone about the point's inward normal (the angle from the normal uniform in [0, atan μ], the
azimuth uniform), its magnitude uniform in ``force``; a point and force whose pusher would
stand inside the arm (``ndo_pin.contact.occlusion``: the ray from the point against the
force runs through a link, at a joint say) is drawn again. The force is in world axes at the pose
``q`` the arm holds; the point in the body's frame (the URDF link's frame, which franky-sim's
FR3 bodies share), so the server moves it with the body (``Push.point``).

The surfaces of a model without meshes of its own that has the FR3's kinematics (franky's
``model_urdf``) are the FR3's of franky-sim (``ndo_pin.live.localizing.surfaces_for``).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from ndo_pin.contact.fit import prepared
from ndo_pin.contact.occlusion import occluded
from ndo_pin.errors import InvalidInputError
from ndo_pin.live.pushes import BODIES, Push

__all__ = ["REDRAWS", "body_of", "surface_pushes", "world_point"]

REDRAWS = 50  # draws of a push at most until its pusher can stand there


def body_of(link: str) -> str | None:
    """The ``Push`` body of a URDF link name (``fr3_link5`` → ``link5``), or None."""
    for body in BODIES:
        if link == body or link.endswith(f"_{body}"):
            return body
    return None


def surface_pushes(
    count: int,
    model: pin.Model,
    surfaces,
    q: ArrayLike,
    *,
    start: float,
    spacing: float = 1.0,
    duration: tuple[float, float] = (0.3, 0.5),
    force: tuple[float, float] = (10.0, 25.0),
    bodies: tuple[str, ...] = ("link4", "link5", "link7"),
    mu: float = 0.5,
    seed: int = 0,
) -> tuple[Push, ...]:
    """``count`` seeded pushes at surface points (module docstring), one every ``spacing`` s.

    Args:
        count: number of pushes.
        model: the robot (its joint frames are the surfaces' frames).
        surfaces: its candidate points (``ContactSurfaces``).
        q: the pose the arm holds [rad], (nq,): it turns the normals into world axes.
        start: the first push's start on the robot's clock [s].
        spacing: from one start to the next [s]; must exceed the longest duration.
        duration: (shortest, longest) [s]. force: (least, most) magnitude [N].
        bodies: drawn from uniformly (``BODIES`` names carrying candidates).
        mu: the friction coefficient of the cone the forces lie in.
        seed: seed of every draw.

    Raises:
        InvalidInputError: a body without candidates, a duration not below the spacing.
    """
    if not duration[1] < spacing:
        raise InvalidInputError(
            f"expected the longest duration {duration[1]!r} s below the spacing {spacing!r} s"
        )
    by_body = {body_of(name): i for i, name in enumerate(surfaces.links)}
    missing = [b for b in bodies if b not in by_body]
    if missing:
        raise InvalidInputError(
            f"expected bodies with surface points {sorted(k for k in by_body if k)}, got {missing}"
        )
    # every candidate's world point and outward normal, as the localizer's occlusion test
    # poses them (ndo_pin.contact.search.unoccluded)
    every = np.arange(len(surfaces))
    posed = prepared(model, surfaces, mu)
    world, normal = posed.world_points(np.asarray(q, dtype=float), every, surfaces.normal)
    rng = np.random.default_rng(seed)
    pushes = []
    for i in range(int(count)):
        for _ in range(REDRAWS):  # a point whose pusher would stand inside the arm: again
            body = str(rng.choice(bodies))
            link = by_body[body]
            k = int(rng.choice(np.flatnonzero(surfaces.link == link)))
            direction = _in_cone(-normal[k], mu, rng)
            if not occluded(world[k][None], direction[None], world, surfaces.spacing, normal)[0]:
                break
        frame = model.frames[model.getFrameId(surfaces.links[link], pin.FrameType.BODY)]
        local = frame.placement.actInv(surfaces.point[k])  # joint frame -> link frame
        magnitude = rng.uniform(*force)
        pushes.append(Push(body, tuple(magnitude * direction), start + i * spacing,
                           float(rng.uniform(*duration)), tuple(local)))  # fmt: skip
    return tuple(pushes)


def _in_cone(axis: np.ndarray, mu: float, rng: np.random.Generator) -> np.ndarray:
    """A unit vector within atan(μ) of ``axis`` (unit)."""
    helper = np.array([1.0, 0.0, 0.0]) if abs(axis[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(axis, helper)
    u /= np.linalg.norm(u)
    v = np.cross(axis, u)
    tilt, turn = rng.uniform(0.0, np.arctan(mu)), rng.uniform(0.0, 2.0 * np.pi)
    return np.cos(tilt) * axis + np.sin(tilt) * (np.cos(turn) * u + np.sin(turn) * v)


def world_point(model: pin.Model, surfaces, q: ArrayLike, push: Push) -> np.ndarray:
    """Where ``push`` acts at the pose ``q``, world frame [m], (3,) (its body's link frame
    found in ``model`` by the surfaces' link name)."""
    link = next(name for name in surfaces.links if body_of(name) == push.body)
    data = model.createData()
    pin.framesForwardKinematics(model, data, np.asarray(q, dtype=float))
    frame = model.getFrameId(link, pin.FrameType.BODY)
    return data.oMf[frame].act(np.asarray(push.point, dtype=float))
