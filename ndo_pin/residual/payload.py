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
* ``baseline=(log0, f_hat0)``: an unloaded run of the same trajectory; the two runs are
  aligned in time first (``alignment``: the lag from the positions' cross-correlation, as
  they start at different instants with different jitter), its residual is read at the
  aligned stamps and subtracted where it exists, which removes what both runs share (model
  error, friction). A baseline that covers less than half the window is refused.
* Standard errors are Newey–West (HAC, ``hac``): the residual's samples are correlated over
  the observer's lag and the trajectory's repeats, and σ̂²(YᵀY)⁻¹ would understate them
  several times. ``significant`` says whether the mass is above 3 of them; a mass that is
  not, or a COM beyond the robot's reach, warns (:class:`PayloadWarning`).
* The poses must excite the parameters: with the columns scaled (1 kg, 0.1 kg·m,
  0.01 kg·m²), directions whose singular value is below ``rcond``·σ_max are not estimated
  (minimum-norm solution: the COM component along them stays 0), reported in
  ``unexcited`` and announced by a :class:`PoorExcitationWarning`.
"""

from __future__ import annotations

import math
import warnings
from typing import Any

import numpy as np
import pinocchio as pin

from ndo_pin.checks import finite_number
from ndo_pin.errors import InvalidInputError
from ndo_pin.identification.filtering import filter_motion
from ndo_pin.identification.regressor import INERTIAL_NAMES
from ndo_pin.logs import JointLog, configuration
from ndo_pin.models.source import as_model
from ndo_pin.residual.alignment import _SPAN, align_baseline, resample, residual_array
from ndo_pin.residual.hac import hac_covariance
from ndo_pin.residual.load_regressor import chain_reach, load_regressors, point_inertia
from ndo_pin.residual.payload_estimate import (
    PayloadEstimate,
    PayloadWarning,
    PoorExcitationWarning,
)

__all__ = ["PayloadEstimate", "PayloadWarning", "PoorExcitationWarning", "estimate_payload"]

_SCALE = np.array([1.0, 0.1, 0.1, 0.1, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01])
_MASS_LEAK = 0.1
"""The mass is not identifiable when more than this share of its (scaled) axis lies in the
directions the log does not excite."""


def _optional_time(name: str, value: Any) -> float | None:
    return None if value is None else finite_number(name, value, "[s]")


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
        baseline: (unloaded log, its f_hat) of the same trajectory, aligned in time and
            subtracted first.
        start: first time used [s] (e.g. after the load was attached); None for the start
            plus the filter's edge.
        end: last time used [s]; None for the end.
        delay: the residual's delay behind f_dis [s], compensated (≥ 0, at most a quarter
            of the log); None: the ``Estimate``'s own lag (``Estimate.lag``: 1/K of a
            momentum observer), 0 for a plain array.
        cutoff: the velocity filter's cut-off [Hz].
        stride: use every stride-th sample (the residual is smooth; ≥ 1).
        rcond: relative singular value below which a direction counts as unexcited, in (0, 1).

    Returns:
        A :class:`PayloadEstimate`.

    Raises:
        InvalidInputError: an unknown frame, shapes that do not fit, no sample in the
            window, a delay beyond a quarter of the log, a malformed or too short baseline,
            settings that are not numbers; each names the argument.

    Warns:
        PoorExcitationWarning: parameters the poses do not excite.
        PayloadWarning: a mass not distinguishable from zero, or a COM beyond the reach.
    """
    model = as_model(model)
    if not isinstance(log, JointLog):
        raise InvalidInputError(f"expected a JointLog, got {type(log).__name__}")
    if not isinstance(frame, str) or not model.existFrame(frame):
        raise InvalidInputError(
            f"expected frame as the name of a frame of the model, got {frame!r}"
        )
    if delay is None:
        delay = getattr(f_hat, "lag", 0.0)
    delay = finite_number("delay", delay, "[s]")
    start, end = _optional_time("start", start), _optional_time("end", end)
    if not 0.0 < finite_number("rcond", rcond) < 1.0:
        raise InvalidInputError(f"expected rcond in (0, 1), got {rcond!r}")
    log = log.for_model(model)
    duration = float(log.t[-1] - log.t[0])
    if not 0.0 <= delay <= 0.25 * duration:
        raise InvalidInputError(
            f"expected a delay in [0, {0.25 * duration:.4g}] s (>= 0, at most a quarter of the"
            f" log's {duration:.4g} s; a momentum observer of gain K lags by 1/K), got {delay!r}"
        )
    residual = residual_array(f_hat, len(log.t), model.nv)
    low = -np.inf if start is None else start
    high = np.inf if end is None else end
    lag, shifted, step = 0.0, None, 0.0
    if baseline is not None:
        shifted, low, high, lag, step = align_baseline(baseline, log, model, low, high)
    motion = filter_motion(log.t, log.q, log.dq, cutoff=cutoff, stride=stride)
    keep = (motion.t >= low) & (motion.t + delay <= min(high, log.t[-1]))
    if not np.any(keep):
        raise InvalidInputError(f"expected samples between start {start} and end {end} s")
    frame_id = model.getFrameId(frame)
    q = configuration(model, motion.q[keep])
    Y = load_regressors(model, frame_id, q, motion.dq[keep], motion.ddq[keep])
    A_full = Y.reshape(-1, 10)
    columns = 10 if inertia else 4
    A = A_full[:, :columns] * _SCALE[:columns]
    u, sigma, vt = np.linalg.svd(A, full_matrices=False)
    strong = sigma > rcond * sigma[0]

    def target_at(at_lag: float) -> np.ndarray:
        values = residual if shifted is None else residual - shifted(at_lag)
        return -resample(motion.t[keep] + delay, log.t, values).reshape(-1)

    if shifted is not None:  # the lag that the payload explains best (``alignment``)
        lags = lag + step * np.linspace(-_SPAN, _SPAN, 41)
        misfit = []
        for candidate in lags:
            b = target_at(candidate)
            misfit.append(np.linalg.norm(b - u[:, strong] @ (u[:, strong].T @ b)))
        lag = float(lags[int(np.argmin(misfit))])
    target = target_at(lag)
    known = np.zeros_like(target)
    for _ in range(1 if inertia else 3):
        x = vt[strong].T @ ((u[:, strong].T @ (target - known)) / sigma[strong])
        theta = x * _SCALE[:columns]
        if not inertia:
            known = A_full[:, 4:] @ point_inertia(theta[1:4], theta[0])
    error = target - known - A @ x
    leak = np.linalg.norm(vt[~strong], axis=0) if np.any(~strong) else np.zeros(columns)
    unexcited = tuple(INERTIAL_NAMES[i] for i in np.flatnonzero(leak > 0.5))
    # m leaning on an unexcited direction: its estimate takes that direction as zero, so its
    # σ (from the excited ones) says nothing; e.g. one joint sees m only with the COM along
    # the arm (its torque is the load's moment about the axis), a 19 % leak on a pendulum
    confounded = bool(leak[0] > _MASS_LEAK) and "m" not in unexcited
    inverse = vt[strong].T @ np.diag(1.0 / sigma[strong] ** 2) @ vt[strong]
    hac = hac_covariance(A, error, inverse, model.nv)
    std = np.sqrt(np.maximum(np.diag(hac.covariance), 0.0)) * _SCALE[:columns]
    std[list(INERTIAL_NAMES.index(n) for n in unexcited)] = np.inf
    if confounded:
        std[0] = np.inf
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
    if m and math.isfinite(std[0]):
        com_std = np.sqrt(std[1:4] ** 2 + (com * std[0]) ** 2) / abs(m)
    else:  # no mass, or none identifiable: c = h/m is not known either
        com_std = np.full(3, np.inf)
    significant = bool(m > 3.0 * std[0])
    if not np.isfinite(std[0]):
        warnings.warn(
            f"payload at {frame!r}: the mass is not identifiable from this log: its torques on"
            f" {model.nv} joint(s) do not separate it from the "
            f"{', '.join(n for n in unexcited if n != 'm') or 'other parameters'} (move more"
            " joints, or through more orientations and accelerations); the "
            f"{m:.4g} kg found is not a measurement",
            PayloadWarning,
            stacklevel=2,
        )
    elif not significant:
        warnings.warn(
            f"payload at {frame!r}: mass {m:.4g} ± {std[0]:.2g} kg is not distinguishable from"
            " zero (below 3 standard errors): no load, or one too light for this residual",
            PayloadWarning,
            stacklevel=2,
        )
    reach = chain_reach(model, frame_id)
    if significant and np.linalg.norm(com) > reach:
        warnings.warn(
            f"payload at {frame!r}: COM {np.linalg.norm(com):.3g} m from the frame, beyond the"
            f" robot's reach of {reach:.3g} m: not a load it can hold (a model error?)",
            PayloadWarning,
            stacklevel=2,
        )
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
        significant=significant,
        effective_samples=hac.effective_samples,
        lag=lag,
    )
