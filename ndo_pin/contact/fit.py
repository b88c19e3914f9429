"""The pieces every localization shares: a model's candidates made ready, and the fit.

``Prepared`` holds, for one (model, surfaces, μ): the cone edges of every candidate in its
joint's frame, each link's frame in its joint's frame, the number of joints that move each
joint (its depth), neighbours on the same link, and a Pinocchio ``Data``. ``blocks`` forms
the weighted Jacobian blocks of samples (``ndo_pin.contact.kernel``); ``fit`` scores
candidates on them.

Scores: χ² (the weighted misfit squared) plus a penalty of ``DEPTH_PENALTY`` per joint that
moves the candidate's link (capped at ``DEPTH_CAP``): a distal link, moved by more joints,
fits noise better for the freedom alone (with no penalty, touches on links 1–2 of a Panda
were blamed on distal links: docs/contact.md), as an information criterion charges a model
for its parameters. A prior on the force, ‖F‖²/``FORCE_SCALE``², keeps a point near a
joint's axis from explaining a torque by a force of kilonewtons (real touches on a Panda's
link 4, tests/test_contact_touches.py); pushes of tens of newtons pay a few hundredths.
"""

from __future__ import annotations

import weakref

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike
from scipy.spatial import cKDTree

from ndo_pin.contact.cone import cone_edges
from ndo_pin.contact.surfaces import ContactSurfaces
from ndo_pin.errors import InvalidInputError

__all__ = ["DEPTH_CAP", "DEPTH_PENALTY", "FORCE_SCALE", "Prepared", "check_sigma", "prepared"]

DEPTH_PENALTY = 2.0  # χ² per joint moving the link
DEPTH_CAP = 7  # joints counted at most
FORCE_SCALE = 100.0  # [N] the prior's scale on the force's size: ‖F‖²/F₀² is added to χ²
RIDGE = 1.0 / FORCE_SCALE**2
KNN = 12  # neighbours of a candidate in the table a particle moves by
FINE = 3.0  # the refinement's candidates are this many times closer than the surfaces'

_PREPARED: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


class Prepared:
    """A model's candidates ready for fitting (see the module's docstring)."""

    def __init__(
        self, model: pin.Model, surfaces: ContactSurfaces, mu: float, fine: bool = True
    ) -> None:
        if int(surfaces.joint.max()) >= model.njoints:
            raise InvalidInputError(
                f"expected surfaces of this model ({model.njoints - 1} joints), got candidates"
                f" on joint {int(surfaces.joint.max())}"
            )
        self.model, self.surfaces, self.mu = model, surfaces, float(mu)
        self.data = model.createData()
        self.G = np.ascontiguousarray(cone_edges(surfaces.normal, mu))
        self.point = np.ascontiguousarray(surfaces.point)
        self.joint = np.ascontiguousarray(surfaces.joint.astype(np.int64))
        self.joints = np.unique(self.joint)
        depth = np.array([len(model.supports[j]) - 1 for j in range(model.njoints)])
        self.depth = depth
        self.penalty = DEPTH_PENALTY * np.minimum(depth, DEPTH_CAP)[self.joint]
        placements = []
        for name in surfaces.links:
            frame = model.frames[model.getFrameId(name, pin.FrameType.BODY)]
            placements.append(frame.placement)
        self.link_placement = placements
        self._trees = {}
        for link in range(len(surfaces.links)):
            members = np.flatnonzero(surfaces.link == link)
            self._trees[link] = (members, cKDTree(surfaces.point[members]))
        self._fine = None if fine else self
        self._knn = None
        self._placed = None  # (q's bytes, R, o) of placements

    def near(self, points: np.ndarray, links: np.ndarray, radius: float) -> np.ndarray:
        """The candidates within ``radius`` [m] of any of ``points`` (n, 3) (joint frames)
        on the same ``links`` (n,) (indices into ``surfaces.links``), sorted."""
        found = [np.zeros(0, dtype=np.int64)]
        for link in np.unique(links):
            members, tree = self._trees[int(link)]
            for near in tree.query_ball_point(points[links == link], radius):
                found.append(members[near])
        return np.unique(np.concatenate(found))

    @property
    def knn(self) -> np.ndarray:
        """(k, ``KNN``) each candidate's nearest candidates on its link (itself first;
        repeated where a link has fewer), made on first use."""
        if self._knn is None:
            table = np.empty((len(self.surfaces), KNN), dtype=np.int64)
            for members, tree in self._trees.values():
                if len(members) == 0:
                    continue
                _, near = tree.query(self.surfaces.point[members], k=min(KNN, len(members)))
                near = near.reshape(len(members), -1)
                table[members] = members[np.resize(near, (KNN, len(members))).T
                                         if near.shape[1] < KNN else near]  # fmt: skip
            self._knn = table
        return self._knn

    @property
    def fine(self) -> Prepared:
        """The same surfaces sampled ``FINE`` times closer (made on first use)."""
        if self._fine is None:
            from ndo_pin.contact.surfaces import contact_surfaces

            spacing = max(self.surfaces.spacing / FINE, 0.002)
            surfaces = contact_surfaces(
                self.model, urdf=self.surfaces.urdf, spacing=spacing,
                package_dirs=self.surfaces.package_dirs,
            )  # fmt: skip
            self._fine = Prepared(self.model, surfaces, self.mu, fine=False)
        return self._fine

    def jacobians(self, q: np.ndarray, w: np.ndarray) -> np.ndarray:
        """(S, njoints, 6, nv) every joint's Jacobian (its own frame) at the samples q
        (S, nq), columns weighted by w (zero for the joints without candidates)."""
        model, data = self.model, self.data
        J = np.zeros((len(q), model.njoints, 6, model.nv))
        for s in range(len(q)):
            pin.computeJointJacobians(model, data, q[s])
            for j in self.joints:
                J[s, j] = pin.getJointJacobian(model, data, int(j), pin.LOCAL)
        J *= w
        return J

    def blocks(
        self, q: np.ndarray, r: np.ndarray, w: np.ndarray, J: np.ndarray | None = None
    ) -> tuple:
        """The weighted blocks (S, njoints, ...) of samples q (S, nq), r (S, nv) (``J``:
        their ``jacobians``, if made already)."""
        from ndo_pin.contact import kernel

        return kernel.blocks(self.jacobians(q, w) if J is None else J, r * w)

    def fit(self, blocks: tuple, index: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(χ² (S, n), F (S, n, 3) in the joints' frames) for the candidates ``index``."""
        from ndo_pin.contact import kernel  # numba: imported when first used

        return kernel.fit(blocks, self.joint, self.point, self.G, index, RIDGE)

    def rank(self, q: np.ndarray, joint: int, w: np.ndarray) -> int:
        """The rank of joint ``joint``'s weighted Jacobian at q: the joints that see it."""
        J = pin.computeJointJacobian(self.model, self.data, q, int(joint)) * w
        return int(_ranks(J[None])[0])

    def ranks(self, q: np.ndarray, w: np.ndarray, J: np.ndarray | None = None) -> dict[int, int]:
        """{joint: ``rank(q, joint, w)``} for every joint with candidates, in one batched SVD
        (a tracker's onset asks for all; ``J``: (njoints, 6, nv) the ``jacobians`` at q)."""
        if J is None:
            J = self.jacobians(np.asarray(q, dtype=float)[None], w)[0]
        return dict(zip(self.joints.tolist(), _ranks(J[self.joints]).tolist(), strict=True))

    def world_points(
        self, q: np.ndarray, index: np.ndarray, F_local: np.ndarray | None = None
    ) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
        """(n, 3) [m] world points of the candidates ``index`` at q, and with ``F_local``
        (n, 3) their forces in the world frame (n, 3)."""
        R, o = self.placements(q)
        joint = self.joint[index]
        rotation = R[joint]
        out = np.einsum("nab,nb->na", rotation, self.point[index]) + o[joint]
        if F_local is None:
            return out
        return out, np.einsum("nab,nb->na", rotation, F_local)

    def placements(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Every joint's world rotation (njoints, 3, 3) and origin (njoints, 3) [m] at q
        (those of the last q asked for are kept: a report asks several times)."""
        key = np.asarray(q, dtype=float).tobytes()
        if self._placed is None or self._placed[0] != key:
            pin.forwardKinematics(self.model, self.data, q)
            oMi = self.data.oMi
            R = np.array([oMi[j].rotation for j in range(self.model.njoints)])
            o = np.array([oMi[j].translation for j in range(self.model.njoints)])
            self._placed = (key, R, o)
        return self._placed[1], self._placed[2]

    def world(self, q: np.ndarray, index: int, F_local: np.ndarray):
        """(point (3,), point in the link's frame (3,), force (3,)) at configuration q."""
        R, o = self.placements(q)
        joint = int(self.joint[index])
        p = self.point[index]
        link = int(self.surfaces.link[index])
        local = self.link_placement[link].actInv(p)
        return R[joint] @ p + o[joint], np.asarray(local), R[joint] @ F_local


def _ranks(J: np.ndarray) -> np.ndarray:
    """(n,) the numerical rank of each matrix of J (n, 6, nv): its singular values above
    1e-6 of its largest."""
    s = np.linalg.svd(J, compute_uv=False)
    return np.sum(s > 1e-6 * np.maximum(s[:, :1], 1e-300), axis=1)


def prepared(model: pin.Model, surfaces: ContactSurfaces, mu: float) -> Prepared:
    """The ``Prepared`` of (model, surfaces, μ), made once (kept while ``surfaces`` lives)."""
    entries = _PREPARED.setdefault(surfaces, {})
    key = (id(model), float(mu))
    found = entries.get(key)
    if found is None or found.model is not model:
        found = entries[key] = Prepared(model, surfaces, mu)
    return found


def check_sigma(sigma: ArrayLike | None, nv: int) -> np.ndarray:
    """w = 1/σ (nv,) from σ [N·m] (a number or (nv,)); σ = ``DEFAULT_SIGMA`` if None."""
    from ndo_pin.contact.results import DEFAULT_SIGMA

    value = DEFAULT_SIGMA if sigma is None else sigma
    try:
        s = np.broadcast_to(np.asarray(value, dtype=float), (nv,)).copy()
    except (TypeError, ValueError):
        raise InvalidInputError(
            f"expected sigma as a positive number or (nv,) = ({nv},) [N·m], got {value!r:.80}"
        ) from None
    if not np.all(np.isfinite(s) & (s > 0)):
        raise InvalidInputError(f"expected sigma > 0 and finite [N·m], got {s.tolist()}")
    return 1.0 / s
