"""``estimate_payload``: the mass, centre of mass (and inertia) of a load, from the residual.

A rigid load fixed at frame F adds to the joint torques Y_F(q, q̇, q̈) π, with π its ten
dynamic parameters in F (``Inertia.toDynamicParameters()`` order: m, m c, inertia about F's
origin) and Y_F = J_F(q)ᵀ B_F, J_F the frame Jacobian (LOCAL) and B_F Pinocchio's body
regressor of F (``frameBodyRegressor``: gravity included, 6 × 10). The model does not know
the load, so its residual is f_dis = −Y_F π (the sign of eq. 3: f̂ > 0 helps the motors),
and π follows by least squares over the samples: min Σ_k ‖Y_F,k π + f̂_k‖².

* ``inertia=False`` fits (m, m c) only and treats the load as a point mass at c: its
  rotational inertia about F's origin, m(cᵀc·1 − c cᵀ), is moved to the known side and the
  fit repeated (three passes; for slow motion it hardly matters).
* q̈ comes from the zero-phase filtered velocity (``identification.filtering``); f̂ lags
  f_dis by the observer's dynamics, which ``delay`` [s] compensates to first order (a
  momentum observer of gain K lags by 1/K at low frequency).
* ``baseline=(log0, f_hat0)``: an unloaded run of the same trajectory; its residual,
  interpolated to the loaded run's time stamps, is subtracted first, which removes what
  both runs share (model error, friction).
* Standard errors are σ̂·√diag((YᵀY)⁻¹) with σ̂² the residual variance. Consecutive samples of
  f̂ are correlated (it is filtered), so they are optimistic (lower bounds).
* The poses must excite the parameters: with the columns scaled (1 kg, 0.1 kg·m,
  0.01 kg·m²), directions whose singular value is below ``rcond``·σ_max are not estimated
  (minimum-norm solution: the COM component along them stays 0), reported in
  ``unexcited`` and announced by a :class:`PoorExcitationWarning`.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin

from ndo_pin.checks import finite_number
from ndo_pin.errors import InvalidInputError, NdoWarning
from ndo_pin.identification.filtering import filter_motion
from ndo_pin.identification.regressor import INERTIAL_NAMES
from ndo_pin.logs import JointLog, configuration
from ndo_pin.models.source import as_model

__all__ = ["PayloadEstimate", "PoorExcitationWarning", "estimate_payload"]

_SCALE = np.array([1.0, 0.1, 0.1, 0.1, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01])


class PoorExcitationWarning(NdoWarning):
    """The poses of a log do not excite some parameter; its estimate is not from the data."""


@dataclass(frozen=True, eq=False)
class PayloadEstimate:
    """A rigid load's inertial parameters estimated from the residual.

    Attributes:
        mass: m [kg].
        com: centre of mass in the frame's axes, from its origin [m], (3,).
        inertia: rotational inertia about the centre of mass, frame axes [kg·m²], (3, 3);
            None unless estimated (``inertia=True``).
        parameters: π in ``Inertia.toDynamicParameters()`` order, (4,) or (10,).
        standard_errors: of ``parameters``, same shape (inf where unexcited).
        mass_std: standard error of m [kg].
        com_std: standard errors of c [m], (3,) (first order: δc ≈ (δh − c δm)/m).
        samples: samples used.
        residual_rms: RMS of f̂ + Y π per joint after the fit [N·m], (nv,).
        unexcited: names of the parameters the poses did not excite.
        frame: the frame's name.
    """

    mass: float
    com: np.ndarray
    inertia: np.ndarray | None
    parameters: np.ndarray
    standard_errors: np.ndarray
    mass_std: float
    com_std: np.ndarray
    samples: int
    residual_rms: np.ndarray
    unexcited: tuple[str, ...]
    frame: str

    def __post_init__(self) -> None:
        for array in (
            self.com,
            self.inertia,
            self.parameters,
            self.standard_errors,
            self.com_std,
            self.residual_rms,
        ):
            if array is not None:
                array.flags.writeable = False


def _f_hat(f_hat: Any, count: int, nv: int) -> np.ndarray:
    values = np.asarray(getattr(f_hat, "f_hat", f_hat), dtype=float)
    if values.shape != (count, nv) or not np.all(np.isfinite(values)):
        raise InvalidInputError(
            f"expected f_hat as finite values of shape ({count}, {nv}) (one row per log sample),"
            f" got shape {values.shape}"
        )
    return values


def _resample(at: np.ndarray, t: np.ndarray, values: np.ndarray) -> np.ndarray:
    """``values`` (N, nv) at stamps ``t`` linearly interpolated to ``at``, (n, nv)."""
    return np.column_stack([np.interp(at, t, column) for column in values.T])


def _regressors(model, frame_id, q, dq, ddq) -> np.ndarray:
    data = model.createData()
    rows = np.empty((len(q), model.nv, 10))
    for k in range(len(q)):
        pin.rnea(model, data, q[k], dq[k], ddq[k])
        pin.updateFramePlacements(model, data)
        body = pin.frameBodyRegressor(model, data, frame_id).copy()
        jacobian = pin.computeFrameJacobian(model, data, q[k], frame_id, pin.LOCAL)
        rows[k] = jacobian.T @ body
    return rows


def _point_inertia(h: np.ndarray, m: float) -> np.ndarray:
    """Inertia about the origin of a point mass m at c = h/m, in the last 6 parameters."""
    if m <= 0.0:
        return np.zeros(6)
    c = h / m
    about = m * (c @ c * np.eye(3) - np.outer(c, c))
    return about[[0, 0, 1, 0, 1, 2], [0, 1, 1, 2, 2, 2]]


def estimate_payload(
    model: pin.Model | str,
    log: JointLog,
    f_hat: Any,
    frame: str,
    *,
    inertia: bool = False,
    baseline: tuple[JointLog, Any] | None = None,
    start: float | None = None,
    end: float | None = None,
    delay: float | None = None,
    cutoff: float = 10.0,
    stride: int = 5,
    rcond: float = 1e-3,
) -> PayloadEstimate:
    """Estimate a rigid load at ``frame`` from an observer's residual on a log.

    Args:
        model: the model the observer used (best: identified, with its friction told to the
            observer); the load is at one of its frames.
        log: the log the residual was computed on (the loaded run).
        f_hat: the residual, (N, nv) [N·m], or an ``Estimate`` (its ``f_hat``).
        frame: the frame the load is rigidly fixed to.
        inertia: also estimate the rotational inertia (needs rich rotations).
        baseline: (unloaded log, its f_hat) of the same trajectory, subtracted first.
        start: first time used [s] (e.g. after the load was attached); None for the start
            plus the filter's edge.
        end: last time used [s]; None for the end.
        delay: the residual's delay behind f_dis [s], compensated (≥ 0); None: the
            ``Estimate``'s own lag (``Estimate.lag``: 1/K of a momentum observer), 0 for
            a plain array.
        cutoff: the velocity filter's cut-off [Hz].
        stride: use every stride-th sample (the residual is smooth; ≥ 1).
        rcond: relative singular value below which a direction counts as unexcited.

    Returns:
        A :class:`PayloadEstimate`.

    Raises:
        InvalidInputError: unknown frame, shapes that do not fit, no sample in the window.
    """
    model = as_model(model)
    if not isinstance(log, JointLog):
        raise InvalidInputError(f"expected a JointLog, got {type(log).__name__}")
    if not model.existFrame(frame):
        raise InvalidInputError(f"expected a frame of the model, got {frame!r}")
    if delay is None:
        delay = getattr(f_hat, "lag", 0.0)
    if finite_number("delay", delay, "[s]") < 0.0:
        raise InvalidInputError(f"expected a delay >= 0 [s], got {delay!r}")
    log = log.for_model(model)
    residual = _f_hat(f_hat, len(log.t), model.nv)
    if baseline is not None:
        base_log, base_f = baseline
        base_log = base_log.for_model(model)
        base = _f_hat(base_f, len(base_log.t), model.nv)
        residual = residual - _resample(log.t, base_log.t, base)
    motion = filter_motion(log.t, log.q, log.dq, cutoff=cutoff, stride=stride)
    keep = (motion.t >= (-np.inf if start is None else start)) & (
        motion.t <= (np.inf if end is None else end) - delay
    )
    if not np.any(keep):
        raise InvalidInputError(f"expected samples between start {start} and end {end} s")
    q = configuration(model, motion.q[keep])
    Y = _regressors(model, model.getFrameId(frame), q, motion.dq[keep], motion.ddq[keep])
    target = -_resample(motion.t[keep] + delay, log.t, residual).reshape(-1)
    A_full = Y.reshape(-1, 10)
    columns = 10 if inertia else 4
    A = A_full[:, :columns] * _SCALE[:columns]
    u, sigma, vt = np.linalg.svd(A, full_matrices=False)
    strong = sigma > rcond * sigma[0]
    known = np.zeros_like(target)
    for _ in range(1 if inertia else 3):
        x = vt[strong].T @ ((u[:, strong].T @ (target - known)) / sigma[strong])
        theta = x * _SCALE[:columns]
        if not inertia:
            known = A_full[:, 4:] @ _point_inertia(theta[1:4], theta[0])
    error = target - known - A @ x
    dof = max(len(error) - int(strong.sum()), 1)
    variance = error @ error / dof
    leak = np.linalg.norm(vt[~strong], axis=0) if np.any(~strong) else np.zeros(columns)
    unexcited = tuple(INERTIAL_NAMES[i] for i in np.flatnonzero(leak > 0.5))
    covariance = vt[strong].T @ np.diag(variance / sigma[strong] ** 2) @ vt[strong]
    std = np.sqrt(np.diag(covariance)) * _SCALE[:columns]
    std[list(INERTIAL_NAMES.index(n) for n in unexcited)] = np.inf
    if unexcited:
        warnings.warn(
            f"the poses of the log do not excite the payload's {', '.join(unexcited)} at"
            f" frame {frame!r}: those are not estimated (move the load through more"
            " orientations)",
            PoorExcitationWarning,
            stacklevel=2,
        )
    m = float(theta[0])
    com = theta[1:4] / m if m > 0 else np.zeros(3)
    com_std = np.sqrt(std[1:4] ** 2 + (com * std[0]) ** 2) / abs(m) if m else np.full(3, np.inf)
    rotational = None
    if inertia:
        rotational = pin.Inertia.FromDynamicParameters(theta).inertia if m > 0 else np.zeros((3, 3))
    return PayloadEstimate(
        mass=m,
        com=com,
        inertia=rotational,
        parameters=theta,
        standard_errors=std,
        mass_std=float(std[0]),
        com_std=com_std,
        samples=int(keep.sum()),
        residual_rms=np.sqrt(np.mean(error.reshape(-1, model.nv) ** 2, axis=0)),
        unexcited=unexcited,
        frame=frame,
    )
