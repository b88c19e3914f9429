"""What the data can tell: base parameters, the regressor's condition number, unexcited ones.

Not every parameter moves the joint torques: a base body turning about a vertical axis shows
only its I_zz; masses and first moments of a chain appear only in combinations. With the
stacked regressor W scaled column by column by the parameter scales s (so that the test
does not depend on units), QR decomposition with column pivoting (Businger–Golub) orders
the columns by how much new torque each adds; the first r, with |R_kk| > rcond·|R_00|, are
a set of BASE parameters (the standard construction of Gautier 1991): every other column is,
to that tolerance, a combination of them, so its parameter can only be told in that
combination. The condition number is σ_max/σ_min of the scaled base columns.

A parameter is reported UNEXCITED when its unit vector has a component larger than 0.5 in
the span of the scaled W's weak directions: those whose σ²/n (the mean squared torque a unit
step along them causes, n torque rows) is at most the regularisation ρ, or σ ≤ rcond·σ_max.
Along them the prior outweighs the data (``consistency``): the data do not fix that
parameter, and its identified value is what the regularisation toward the URDF makes it.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from scipy import linalg

from ndo_pin.errors import NdoWarning

__all__ = ["Excitation", "ExcitationWarning", "excitation", "excitation_problems"]

_LEAK = 0.5


class Excitation(NamedTuple):
    """How well the data determine the parameters.

    Attributes:
        rank: r, the number of base parameters.
        base: indices of a set of base parameters, (r,).
        condition_number: σ_max/σ_min of the scaled base columns [1].
        unexcited: indices of parameters not fixed by the data, sorted.
        singular_values: σ of the scaled regressor, descending, (p,) [N·m per unit of s].
    """

    rank: int
    base: np.ndarray
    condition_number: float
    unexcited: np.ndarray
    singular_values: np.ndarray


def excitation(
    R: np.ndarray, scale: np.ndarray, rows: int, regularization: float, rcond: float = 1e-6
) -> Excitation:
    """Analyse the scaled regressor through its R factor (same singular values as W).

    Args:
        R: a factor of the stacked regressor (RᵀR = WᵀW), (k, p).
        scale: parameter scales s, (p,), > 0.
        rows: n, the number of torque rows stacked.
        regularization: ρ ≥ 0 [N·m²] of the fit.
        rcond: relative tolerance on R_kk and σ.

    Returns:
        An :class:`Excitation`.
    """
    scaled = R * scale
    _, r_piv, order = linalg.qr(scaled, pivoting=True, mode="economic")
    diagonal = np.abs(np.diag(r_piv))
    rank = int(np.count_nonzero(diagonal > rcond * diagonal[0])) if diagonal[0] > 0 else 0
    base = np.sort(order[:rank])
    _, sigma, vt = np.linalg.svd(scaled, full_matrices=True)
    sigma = np.concatenate([sigma, np.zeros(len(scale) - len(sigma))])  # R may have k < p rows
    base_sigma = np.linalg.svd(scaled[:, base], compute_uv=False) if rank else np.ones(1)
    weak = (sigma <= rcond * sigma[0]) | (sigma**2 / rows <= regularization)
    null = vt[weak]
    leak = np.linalg.norm(null, axis=0) if len(null) else np.zeros(len(scale))
    return Excitation(
        rank,
        base,
        float(base_sigma[0] / base_sigma[-1]),
        np.flatnonzero(leak > _LEAK),
        sigma,
    )


class ExcitationWarning(NdoWarning):
    """Logs that do not excite what ``identify`` fits: its numbers are not measurements."""


_STILL = 0.02  # [rad]: a joint moving less than this over all logs stands still
_POSE_GRID = 0.05  # [rad]: poses closer than this per joint count as one
_SHARE = 0.5  # of the parameters unexcited


def excitation_problems(
    positions: list[np.ndarray], parameters: int, unexcited: int, names: tuple[str, ...]
) -> tuple[str, ...]:
    """Why the logs cannot support the fit, one sentence each (empty when they can).

    Args:
        positions: per log, one position per joint [rad], (N, nv).
        parameters: p, the number of parameters fitted.
        unexcited: how many of them the data did not fix.
        names: the joints, (nv,).
    """
    stacked = np.concatenate(positions)
    span = np.ptp(stacked, axis=0)
    problems = []
    if np.all(span < _STILL):
        problems.append(
            f"the logs stand still (every joint moves less than {_STILL} rad): the fit"
            " trades offsets against masses and claims nothing about the dynamics"
        )
    else:
        still = [n for n, s in zip(names, span, strict=True) if s < _STILL]
        if still:
            problems.append(f"joints {still} stand still (they move less than {_STILL} rad)")
    poses = len(np.unique(np.round(stacked / _POSE_GRID), axis=0))
    if poses < parameters:
        problems.append(
            f"the logs visit {poses} distinct poses ({_POSE_GRID} rad apart) for {parameters}"
            " parameters: move through more of the workspace"
        )
    if unexcited > _SHARE * parameters:
        problems.append(
            f"{unexcited} of {parameters} parameters are not excited (kept near the URDF)"
        )
    return tuple(problems)
