"""The search ``certify`` had until commit a360216, kept as a yardstick for ``bench`` only.

λ_max((Y₀ + Y₀ᵀ)⁻¹ Ṁ) at half the velocity vertices for every Sobol configuration, then
L-BFGS-B with finite-difference gradients from the 8 worst (each gradient costs nv + 1 full
vertex evaluations). Not part of the library's API: ``ndo_pin.bench.certify`` times it
against today's ``certify`` in the same run on the models small enough to wait for.
"""

from __future__ import annotations

import itertools

import numpy as np
import pinocchio as pin
from scipy.optimize import minimize

from ndo_pin.certificate.sampling import joint_bounds, sobol_configurations

__all__ = ["threshold_before"]


def threshold_before(model: pin.Model, dq_max: float = 1.0, n_samples: int = 1024) -> float:
    """The old search's largest λ_max((X + Xᵀ)⁻¹ Ṁ) over |q̇ᵢ| ≤ dq_max (no margin)."""
    nv, data = model.nv, model.createData()
    x = np.tril(np.ones((nv, nv)))
    eigenvalues, vectors = np.linalg.eigh(x + x.T)
    whiten = vectors @ np.diag(eigenvalues**-0.5) @ vectors.T
    signs = np.array([(1.0, *s) for s in itertools.product((1.0, -1.0), repeat=nv - 1)])
    vertices, unit = signs * dq_max, np.eye(nv)

    def value(q):
        terms = np.empty((nv, nv, nv))
        for i in range(nv):
            c = pin.computeCoriolisMatrix(model, data, q, unit[i])
            terms[i] = whiten @ (c + c.T) @ whiten
        stacked = np.einsum("vi,ijk->vjk", vertices, terms)
        return float(np.linalg.eigvalsh(stacked)[:, -1].max())

    lower, upper = joint_bounds(model)
    configurations = sobol_configurations(model, n_samples)
    values = np.array([value(q) for q in configurations])
    for q in configurations:
        pin.crba(model, data, q)  # the old search also kept M's eigenvalues per sample
    best = float(values.max())
    span = upper - lower
    for index in np.argsort(values)[::-1][:8]:
        start = configurations[int(index)]
        result = minimize(
            lambda delta, start=start: -value(pin.integrate(model, start, delta)),
            np.zeros(nv),
            method="L-BFGS-B",
            bounds=[(-0.1 * s, 0.1 * s) for s in span[:nv]] if model.nq == nv else None,
            options={"maxiter": 60},
        )
        candidate = pin.integrate(model, start, result.x)
        if model.nq == nv:
            candidate = np.clip(candidate, lower, upper)
        best = max(best, value(candidate))
    return best
