"""Whether a pusher can make a push: the ray from the point against the force meets no
collision mesh of the arm within ``REACH`` (exact ray casts on the URDF's meshes, posed by
Pinocchio; independent of the candidates and normals ``ndo_pin.contact.occlusion`` uses).
Truths for the localization keep only pushes someone could make."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

REACH = 0.3  # [m] free space a pusher needs on the ray from the point against the force


def posed_mesh(model: pin.Model, q, source):
    """Every collision mesh of the URDF ``source`` ((path, package dirs), as
    ``ndo_pin.contact.source.urdf_source`` gives) posed at q, as one trimesh (world)."""
    import trimesh

    from ndo_pin.contact.geometry import link_meshes

    data = model.createData()
    pin.framesForwardKinematics(model, data, np.asarray(q, float))
    posed = []
    for link, parts in link_meshes(*source).items():
        if model.existFrame(link, pin.FrameType.BODY):
            pose = data.oMf[model.getFrameId(link, pin.FrameType.BODY)].homogeneous
            posed += [part.copy().apply_transform(pose) for part in parts]
    return trimesh.util.concatenate(posed)


def reachable(mesh, point, force) -> bool:
    """Whether the ray from ``point`` (3,) [m, world] against ``force`` (3,) [N, world],
    from 2 mm outside, is free of ``mesh`` for ``REACH``."""
    away = -np.asarray(force, float) / np.linalg.norm(force)
    point = np.asarray(point, float)
    hits, _, _ = mesh.ray.intersects_location([point + 0.002 * away], [away])
    return not np.any(np.linalg.norm(hits - point, axis=1) <= REACH)
