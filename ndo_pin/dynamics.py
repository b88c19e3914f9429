"""Nominal rigid-body terms of M(q) q̈ + C(q, q̇) q̇ + G(q) = τ + f_dis, from Pinocchio.

Plain functions of (model, q, dq); each takes an optional ``data`` of that model to reuse
(else it makes a fresh one). ``model`` is anything :func:`ndo_pin.models.as_model` accepts.
Shapes: q (nq,), dq (nv,); results (nv,) or (nv, nv). Bad input (another shape, complex,
strings, NaN/inf, a Data of another model) raises :class:`~ndo_pin.errors.InvalidInputError`.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from ndo_pin.checks import finite_vector, model_data
from ndo_pin.models.source import as_model

__all__ = [
    "coriolis_matrix",
    "gravity",
    "mass_matrix",
    "mass_matrix_derivative",
    "nonlinear_effects",
]


def _inputs(model, data, q, dq=None):
    model = as_model(model)
    q = finite_vector("q", q, model.nq)
    dq = None if dq is None else finite_vector("dq", dq, model.nv)
    return model, model_data(model, data), q, dq


def mass_matrix(model: pin.Model, q: ArrayLike, data: pin.Data | None = None) -> np.ndarray:
    """M(q) by the composite rigid-body algorithm [kg·m² for revolute joints], (nv, nv).

    Pinocchio's C++ CRBA fills the upper triangle only; its Python binding returns the full
    symmetric matrix, which the tests check.
    """
    model, data, q, _ = _inputs(model, data, q)
    return pin.crba(model, data, q)


def nonlinear_effects(
    model: pin.Model, q: ArrayLike, dq: ArrayLike, data: pin.Data | None = None
) -> np.ndarray:
    """C(q, q̇) q̇ + G(q) = RNEA(q, q̇, 0) [N·m], (nv,)."""
    model, data, q, dq = _inputs(model, data, q, dq)
    return pin.nonLinearEffects(model, data, q, dq)


def gravity(model: pin.Model, q: ArrayLike, data: pin.Data | None = None) -> np.ndarray:
    """G(q) = RNEA(q, 0, 0) [N·m], (nv,)."""
    model, data, q, _ = _inputs(model, data, q)
    return pin.computeGeneralizedGravity(model, data, q)


def coriolis_matrix(
    model: pin.Model, q: ArrayLike, dq: ArrayLike, data: pin.Data | None = None
) -> np.ndarray:
    """The Coriolis matrix C(q, q̇) with C q̇ = nonlinear_effects − G and Ṁ = C + Cᵀ, (nv, nv).

    Units [N·m·s] for revolute joints. C is linear in q̇.
    """
    model, data, q, dq = _inputs(model, data, q, dq)
    return pin.computeCoriolisMatrix(model, data, q, dq)


def mass_matrix_derivative(
    model: pin.Model, q: ArrayLike, dq: ArrayLike, data: pin.Data | None = None
) -> np.ndarray:
    """Ṁ(q, q̇) = C(q, q̇) + C(q, q̇)ᵀ, the time derivative of M along q̇ [kg·m²/s], (nv, nv)."""
    coriolis = coriolis_matrix(model, q, dq, data)
    return coriolis + coriolis.T
