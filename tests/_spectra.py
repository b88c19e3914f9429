"""Reference spectra for the certificate and gain-design tests, computed the plain way
(scipy's generalized eigensolver on Pinocchio's C), independent of certify's whitening."""

from __future__ import annotations

import pinocchio as pin
import scipy.linalg


def rate(model, q, dq, gain) -> float:
    """½ λ_min(Y + Yᵀ − Ṁ, M) [1/s] at (q, q̇), with Ṁ = C + Cᵀ."""
    data = model.createData()
    c = pin.computeCoriolisMatrix(model, data, q, dq)
    s = gain + gain.T - c - c.T
    return 0.5 * scipy.linalg.eigh(s, pin.crba(model, data, q), eigvals_only=True)[0]


__all__ = ["rate"]
