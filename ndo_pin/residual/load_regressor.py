"""A rigid load at frame F in the joint torques: its regressor, and its geometry.

The load's ten dynamic parameters π (``Inertia.toDynamicParameters()`` order: m [kg],
m c [kg·m], inertia about F's origin [kg·m²]) enter the joint torques [N·m] linearly as
Y_F(q, q̇, q̈) π, Y_F = J_F(q)ᵀ B_F with J_F the frame Jacobian (LOCAL) and B_F Pinocchio's
body regressor of F (``frameBodyRegressor``, gravity included, 6 × 10).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

__all__ = ["chain_reach", "load_regressors", "point_inertia"]


def load_regressors(
    model: pin.Model, frame_id: int, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray
) -> np.ndarray:
    """Y_F = J_F(q)ᵀ B_F(q, q̇, q̈) per sample, (N, nv, 10), for q (N, nq), q̇ and q̈ (N, nv)."""
    data = model.createData()
    rows = np.empty((len(q), model.nv, 10))
    for k in range(len(q)):
        pin.rnea(model, data, q[k], dq[k], ddq[k])
        pin.updateFramePlacements(model, data)
        body = pin.frameBodyRegressor(model, data, frame_id).copy()
        jacobian = pin.computeFrameJacobian(model, data, q[k], frame_id, pin.LOCAL)
        rows[k] = jacobian.T @ body
    return rows


def point_inertia(h: np.ndarray, m: float) -> np.ndarray:
    """Inertia about the origin of a point mass m at c = h/m, in the last 6 parameters."""
    if m <= 0.0:
        return np.zeros(6)
    c = h / m
    about = m * (c @ c * np.eye(3) - np.outer(c, c))
    return about[[0, 0, 1, 0, 1, 2], [0, 1, 1, 2, 2, 2]]


def chain_reach(model: pin.Model, frame_id: int) -> float:
    """Length of the chain from the base to the frame [m]: no point of the arm is farther."""
    frame = model.frames[frame_id]
    length, joint = float(np.linalg.norm(frame.placement.translation)), frame.parentJoint
    while joint > 0:
        length += float(np.linalg.norm(model.jointPlacements[joint].translation))
        joint = model.parents[joint]
    return length
