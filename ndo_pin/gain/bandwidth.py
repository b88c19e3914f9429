"""``bandwidth``: the poles of the NDO's error dynamics ė = −Y M(q)⁻¹ e frozen at each pose.

At a fixed q the error obeys a linear system with matrix −Y M⁻¹ = −V Λ V⁻¹; its eigenvalues
(real and positive for symmetric Y ≻ 0: Y M⁻¹ is similar to M^(−½) Y M^(−½)) are the
observer's poles at that pose. A first-order mode falls to 5 % at t = ln(20)/λ. With
e(t) = V e^(−Λt) V⁻¹ e(0) and κ = cond(V):

    e^(−λ_max t)/κ ≤ ‖e(t)‖/‖e(0)‖ ≤ κ e^(−λ_min t),

so a step of f_dis at a frozen pose settles to 5 % between ln(20/κ)/λ_max and
ln(20κ)/λ_min. :class:`Bandwidth` reports these over the poses (the poles move with M(q)),
and the nominal ln(20)/λ_min of the slowest mode.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from ndo_pin.checks import real_array
from ndo_pin.errors import GainError, InvalidInputError
from ndo_pin.models.source import as_model
from ndo_pin.observers.gains import gain_matrix

__all__ = ["Bandwidth", "bandwidth"]

LN20 = math.log(20.0)  # e^(−λt) falls to 5 % at t = ln(20)/λ


@dataclass(frozen=True)
class Bandwidth:
    """Poles of −Y M(q)⁻¹ over poses.

    Attributes:
        poles: real parts of the eigenvalues of Y M(q)⁻¹ per pose, ascending [1/s], (P, nv).
        slowest: the smallest pole over all poses [1/s].
        fastest: the largest pole over all poses [1/s].
        settling_time: ln(20)/slowest, the 5 % settling of the slowest mode [s].
        settling_range: (shortest, longest) 5 % settling of a frozen-pose step response,
            max(ln(20/κ), 0)/fastest and ln(20κ)/slowest [s].
        eigenvector_condition: κ, the largest cond(V) of Y M⁻¹ = V Λ V⁻¹ over the poses.
    """

    poles: np.ndarray
    slowest: float
    fastest: float
    settling_time: float
    settling_range: tuple[float, float]
    eigenvector_condition: float


def bandwidth(model: pin.Model | str, gain: float | ArrayLike, q_samples: ArrayLike) -> Bandwidth:
    """The observer's poles λ(Y M(q)⁻¹) at each pose and the settling times they imply.

    Args:
        model: nominal Pinocchio model, or anything ``load_model`` takes.
        gain: the paper's scalar c (Y = c·X) or an (nv, nv) matrix Y.
        q_samples: poses, (P, nq) or (nq,).

    Returns:
        A :class:`Bandwidth`.

    Raises:
        InvalidInputError: q_samples not real numbers, of the wrong shape or not finite.
        GainError: the gain is invalid, or its poles are not all positive (a gain so small
            that they underflow to zero, a non-symmetric Y with a pole of negative real part).
    """
    model = as_model(model)
    y = np.asarray(gain_matrix(model.nv, gain))
    qs = np.atleast_2d(real_array("q_samples", q_samples, copy=False))
    if qs.ndim != 2 or qs.shape[1] != model.nq or qs.shape[0] == 0 or not np.all(np.isfinite(qs)):
        raise InvalidInputError(
            f"expected finite q_samples of shape (P, {model.nq}), got shape {np.shape(q_samples)}"
        )
    data = model.createData()
    poles = np.empty((len(qs), model.nv))
    kappa = 1.0
    for k, q in enumerate(qs):
        system = y @ np.linalg.inv(pin.crba(model, data, q))
        if not np.all(np.isfinite(system)):
            raise GainError(f"expected Y M(q)⁻¹ finite, got inf at pose {k} (q = {q.tolist()})")
        values, vectors = np.linalg.eig(system)
        poles[k] = np.sort(values.real)
        scalar = np.abs(system - values.real.mean() * np.eye(model.nv)).max()
        if scalar > 1e-9 * np.abs(system).max():  # λ·I: any basis works, κ = 1
            kappa = max(kappa, float(np.linalg.cond(vectors)))
    slowest, fastest = float(poles[:, 0].min()), float(poles[:, -1].max())
    if not (slowest > 0.0 and math.isfinite(math.log(20.0 * kappa) / slowest)):
        # a gain of 5e-324 has poles that underflow to 0; of 1e-320, settling times of inf
        raise GainError(
            f"expected the poles of Y M(q)⁻¹ > 0 at every pose, got a slowest pole of"
            f" {slowest!r} 1/s: the gain is not positive definite or too small for float64"
        )
    return Bandwidth(
        poles=poles,
        slowest=slowest,
        fastest=fastest,
        settling_time=LN20 / slowest,
        settling_range=(
            max(math.log(20.0 / kappa), 0.0) / fastest,
            math.log(20.0 * kappa) / slowest,
        ),
        eigenvector_condition=kappa,
    )
