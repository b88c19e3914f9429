"""From joint torques to a wrench at a frame: ŵ solving J_f(q)ᵀ w = τ_ext.

J_f is the frame Jacobian in Pinocchio's LOCAL_WORLD_ALIGNED convention, so w =
[f_x, f_y, f_z, n_x, n_y, n_z] is the force [N] and torque [N·m] at the frame's origin in
world-aligned axes (the convention of ``ndo_pin.sim.plant.Plant``'s external wrench). τ_ext
is whatever an observer attributes to the contact: the NDO's or the momentum observer's
estimate of f_dis, once other disturbances (friction, payload) are known to be small.

The solve is a truncated, optionally damped, SVD pseudo-inverse of Jᵀ (nv × m, m = 6, or 3
for ``force_only``): with Jᵀ = U S Vᵀ, ŵ = V diag(σᵢ/(σᵢ² + λ²)) Uᵀ τ_ext over the singular
values σᵢ > rcond·σ_max; the rest are dropped. Near a singularity (or when nv < m) some wrench
directions produce no joint torque at all: nothing in τ_ext can reveal them. The result says
so instead of silently returning zeros there: ``rank`` counts the observable directions,
``unobservable`` is an orthonormal basis of the rest (ŵ has no component along them: their
true value is unknown, not zero), and ``residual`` is the part of τ_ext that no wrench at this
frame explains (friction, contact elsewhere, model error). σ mixes [m] and [1] units for a
full wrench, so the default rcond = 1e-6 only removes numerically singular directions;
raise it (e.g. 1e-2) or set ``damping`` to tame the amplification of noise near a
singularity, at the cost of bias in the weak directions.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from ndo_pin.checks import finite_number, finite_vector, model_data
from ndo_pin.errors import InvalidInputError
from ndo_pin.models.source import as_model

__all__ = ["WrenchEstimate", "estimate_wrench"]

_MAX_DAMPING = 1e100


@dataclass(frozen=True)
class WrenchEstimate:
    """A wrench estimated from joint torques, with what the joints cannot see.

    Attributes:
        wrench: ŵ = [force [N], torque [N·m]] at the frame origin, world-aligned axes, (6,);
            with ``force_only`` the torque part is zero by assumption.
        rank: number of wrench directions the joint torques determine (≤ 6, or ≤ 3).
        singular_values: σ of Jᵀ (or J_linᵀ), descending, (min(nv, m),) [m or 1].
        unobservable: orthonormal basis of the wrench directions (in the 6-vector's
            coordinates) that produce no joint torque at this q, (6, k), k = m − rank.
        residual: τ_ext − J_fᵀ ŵ [N·m], (nv,): torque no wrench at this frame explains.
        frame: the frame's name.
    """

    wrench: np.ndarray
    rank: int
    singular_values: np.ndarray
    unobservable: np.ndarray
    residual: np.ndarray
    frame: str

    @property
    def force(self) -> np.ndarray:
        """Force at the frame origin, world-aligned [N], (3,)."""
        return self.wrench[:3]

    @property
    def torque(self) -> np.ndarray:
        """Torque about the frame origin, world-aligned [N·m], (3,)."""
        return self.wrench[3:]

    @property
    def full_rank(self) -> bool:
        """Whether every estimated component is determined by the joint torques."""
        return self.unobservable.shape[1] == 0


def _frame_names(model: pin.Model) -> list[str]:
    """The frames' names; a latin-1 URDF read by Pinocchio alone stores names that are not
    UTF-8 (``load_model`` reads the encoding), which Python cannot decode."""
    names = []
    for index in range(model.nframes):
        try:
            names.append(model.frames[index].name)
        except UnicodeDecodeError:
            names.append(f"<frame {index}: name not UTF-8, load the URDF with load_model>")
    return names


def _frame_id(model: pin.Model, frame: str | int) -> int:
    if isinstance(frame, bool | np.bool_):  # True would silently mean frame 1
        raise InvalidInputError(f"expected a frame name or integer id, got {frame!r}")
    if isinstance(frame, np.integer):
        frame = int(frame)
    if isinstance(frame, str):
        if not model.existFrame(frame):
            names = _frame_names(model)
            raise InvalidInputError(f"expected a frame of the model, got {frame!r}; has {names}")
        return model.getFrameId(frame)
    if isinstance(frame, int) and 0 <= frame < model.nframes:
        return frame
    raise InvalidInputError(f"expected a frame name or id in [0, {model.nframes}), got {frame!r}")


def estimate_wrench(
    model: pin.Model | str,
    q: ArrayLike,
    tau_ext: ArrayLike,
    frame: str | int = "tip",
    *,
    rcond: float = 1e-6,
    damping: float = 0.0,
    force_only: bool = False,
    data: pin.Data | None = None,
) -> WrenchEstimate:
    """Estimate the wrench at ``frame`` whose joint torque J_fᵀ w best matches ``tau_ext``.

    Args:
        model: the (nominal) Pinocchio model, or anything :func:`ndo_pin.load_model` accepts.
        q: configuration [rad], (nq,).
        tau_ext: joint torque attributed to the contact [N·m], (nv,), e.g. an observer's
            estimate of f_dis (sign of eq. 3: positive when it helps the motors).
        frame: frame name or id where the wrench acts.
        rcond: singular values ≤ rcond·σ_max are treated as zero (unobservable); in [0, 1).
        damping: λ ≥ 0 of the damped pseudo-inverse σ/(σ² + λ²) [m or 1]; 0 = plain.
        force_only: assume a pure force (no torque) at the frame: solves J_linᵀ f = τ_ext,
            which is what a 3-joint arm can determine.
        data: optional Data of ``model`` to reuse (a Data of another model is refused).

    Returns:
        A :class:`WrenchEstimate`.

    Raises:
        InvalidInputError: unknown frame, wrong shapes, non-finite values, or bad rcond or
            damping.
    """
    model = as_model(model)
    frame_id = _frame_id(model, frame)
    q = finite_vector("q", q, model.nq)
    tau_ext = finite_vector("tau_ext", tau_ext, model.nv)
    rcond = finite_number("rcond", rcond)
    if not 0.0 <= rcond < 1.0:
        raise InvalidInputError(f"expected rcond in [0, 1), got {rcond!r}")
    damping = finite_number("damping", damping, "[m or 1]")
    # λ² must stay finite next to σ², so λ is bounded far above any useful damping.
    if not 0.0 <= damping <= _MAX_DAMPING:
        raise InvalidInputError(
            f"expected a finite damping >= 0 (at most {_MAX_DAMPING:g}), got {damping!r}"
        )
    if not isinstance(force_only, bool | np.bool_):
        raise InvalidInputError(f"expected force_only as True or False, got {force_only!r:.80}")
    data = model_data(model, data)
    jacobian = pin.computeFrameJacobian(model, data, q, frame_id, pin.LOCAL_WORLD_ALIGNED)
    jacobian = np.reshape(jacobian, (6, model.nv))  # eigenpy returns a 6×1 matrix as (6,)
    rows = jacobian[:3] if force_only else jacobian
    u, sigma, vt = np.linalg.svd(rows.T, full_matrices=True)
    size = rows.shape[0]
    keep = sigma > rcond * sigma[0] if sigma.size and sigma[0] > 0.0 else sigma > math.inf
    rank = int(np.count_nonzero(keep))
    inverse = sigma[:rank] / (sigma[:rank] ** 2 + damping**2)
    solution = vt[:rank].T.dot(inverse * u[:, :rank].T.dot(tau_ext))
    unobservable = vt[rank:].T
    wrench = np.zeros(6)
    wrench[:size] = solution
    if force_only:
        unobservable = np.vstack([unobservable, np.zeros((3, unobservable.shape[1]))])
    residual = tau_ext - jacobian.T.dot(wrench)
    for array in (wrench, sigma, unobservable, residual):
        array.setflags(write=False)
    return WrenchEstimate(wrench, rank, sigma, unobservable, residual, model.frames[frame_id].name)
