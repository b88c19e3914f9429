"""Physically consistent least squares: one semidefinite program for all bodies at once.

A body's ten dynamic parameters (m, h = m c, Ī about the joint origin) belong to a real
mass distribution exactly when its pseudo-inertia

    J = [[½ tr(Ī)·1 − Ī,  h],
         [hᵀ,             m]]  ⪰ 0                                    (4 × 4)

(J = ∫ [p; 1][p; 1]ᵀ dm is the second moment of the mass density): P. M. Wensing,
S. Kim, J.-J. E. Slotine, "Linear matrix inequalities for physically consistent inertial
parameter identification: a statistical perspective on the mass distribution", IEEE
Robotics and Automation Letters 3(1):60–67, 2017. J is linear in the parameters, so the
constraint is a linear matrix inequality and the fit a convex program (solved here with
cvxpy and the Clarabel interior-point solver).

The program, in parameters scaled by s (x = θ / s, so that all unknowns are O(1)):

    minimise   (1/n) ‖W θ − τ‖²  +  ρ ‖(θ − θ_nom) / s‖²
    subject to J_i(θ) ⪰ ε·1 for every body i,   armature, viscous, Coulomb ≥ 0

n is the number of torque rows, so the first term is the mean squared torque error [N·m²];
ρ [N·m²] is the regularisation toward the nominal (URDF) parameters θ_nom (default 1e-6,
``identify``): a direction of parameter space that changes the torque by less than √ρ
(1 mN·m) RMS per unit of s stays near θ_nom, one the data excites moves with a relative
bias of about ρ / (ρ + its σ²/n). (Measured on a noise-free closed-loop Panda run: ρ = 1e-4
left a torque error of 4–9 mN·m that the true parameters do not have, ρ = 1e-6 0.2–3 mN·m.)

W enters only through a square-root factor of its normal equations (‖Wθ − τ‖² = ‖Rθ − z‖²
+ const, ``normal``), so the program has p unknowns whatever the log's length. ε = 1e-9
keeps each J strictly positive so the identified model has a positive-definite mass matrix.
"""

from __future__ import annotations

import numpy as np

from ndo_pin.errors import IdentificationError
from ndo_pin.solvers import solve as solve_problem

__all__ = ["project", "pseudo_inertia", "pseudo_inertia_map", "solve"]

_EPSILON = 1e-9


def pseudo_inertia_map() -> np.ndarray:
    """The (16, 10) matrix A with vec(J) = A θ_body (row-major vec of the 4 × 4 J)."""
    A = np.zeros((4, 4, 10))
    # theta = [m, hx, hy, hz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz]
    diagonal = {0: (-1, 1, 1), 1: (1, -1, 1), 2: (1, 1, -1)}
    for axis, signs in diagonal.items():
        for moment, sign in zip((4, 6, 9), signs, strict=True):
            A[axis, axis, moment] = 0.5 * sign
    for (a, b), index in {(0, 1): 5, (0, 2): 7, (1, 2): 8}.items():
        A[a, b, index] = A[b, a, index] = -1.0
    for axis in range(3):
        A[axis, 3, 1 + axis] = A[3, axis, 1 + axis] = 1.0
    A[3, 3, 0] = 1.0
    return A.reshape(16, 10)


def pseudo_inertia(theta: np.ndarray) -> np.ndarray:
    """J of one body from its 10 dynamic parameters, (4, 4) [kg·m², kg·m, kg]."""
    return (pseudo_inertia_map() @ np.asarray(theta, dtype=float)).reshape(4, 4)


def solve(
    R: np.ndarray,
    z: np.ndarray,
    rows: int,
    prior: np.ndarray,
    scale: np.ndarray,
    regularization: float,
    bodies: int,
    nonnegative: np.ndarray,
) -> np.ndarray:
    """θ minimising the regularised torque error under the consistency constraints.

    Args:
        R: a factor of the stacked regressor with ‖Rθ − z‖² = ‖Wθ − τ‖² − const, (k, p).
        z: (k,) [N·m].
        rows: n, the number of torque rows stacked.
        prior: θ_nom, (p,).
        scale: s, (p,), > 0, in the parameters' units.
        regularization: ρ ≥ 0 [N·m²].
        bodies: the first 10·bodies parameters are rigid bodies (pseudo-inertia ⪰ ε·1).
        nonnegative: indices of parameters constrained ≥ 0.

    Returns:
        θ, (p,).

    Raises:
        IdentificationError: the solver did not reach an optimal solution.
    """
    import cvxpy as cp  # here: cvxpy's import costs ~1 s, paid only by a fit that uses it

    p = len(prior)
    x = cp.Variable(p)
    A = R * scale / np.sqrt(rows)
    objective = cp.sum_squares(A @ x - z / np.sqrt(rows))
    objective = objective + regularization * cp.sum_squares(x - prior / scale)
    constraints = []
    J_map = pseudo_inertia_map()
    for i in range(bodies):
        block = slice(10 * i, 10 * i + 10)
        J = cp.Variable((4, 4), PSD=True)
        mapped = (J_map * scale[block]) @ x[block]
        constraints.append(cp.reshape(J, 16, order="C") == mapped - _EPSILON * np.eye(4).ravel())
    if len(nonnegative):
        constraints.append(x[np.asarray(nonnegative)] >= 0.0)
    problem = cp.Problem(cp.Minimize(objective), constraints)
    solve_problem(problem, "the consistency SDP", IdentificationError)
    if problem.status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE) or x.value is None:
        raise IdentificationError(
            f"expected an optimal solution of the consistency SDP, got status {problem.status!r}"
        )
    return project(np.asarray(x.value) * scale, bodies)


def project(theta: np.ndarray, bodies: int) -> np.ndarray:
    """θ with every body's pseudo-inertia J raised to eigenvalues ≥ ε (the SDP's bound).

    The interior-point solver meets J ⪰ ε·1 only to its tolerance (a body can come back with
    principal moments of −6e-9 kg·m²); the nearest J with eigenvalues ≥ ε (in the Frobenius
    norm: its eigenvalues clipped) is a real mass distribution, and θ follows from it exactly:
    m = J₃₃, h = J[:3, 3], Ī = tr(Σ)·1 − Σ with Σ = J[:3, :3].

    Raises:
        IdentificationError: a body that is not finite.
    """
    theta = np.array(theta, dtype=float)
    for i in range(bodies):
        block = theta[10 * i : 10 * i + 10]
        J = pseudo_inertia(block)
        if not np.all(np.isfinite(J)):
            raise IdentificationError(f"the solver returned non-finite parameters for body {i + 1}")
        values, vectors = np.linalg.eigh(0.5 * (J + J.T))
        if values.min() >= _EPSILON:
            continue
        J = (vectors * np.maximum(values, _EPSILON)) @ vectors.T
        sigma = J[:3, :3]
        rotational = np.trace(sigma) * np.eye(3) - sigma
        block[0], block[1:4] = J[3, 3], J[:3, 3]
        block[4:] = rotational[[0, 0, 1, 0, 1, 2], [0, 1, 1, 2, 2, 2]]
        theta[10 * i : 10 * i + 10] = block
    return theta
