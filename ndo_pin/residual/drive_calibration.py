"""``calibrate_drive_gains``: a current-driven arm's torque constants from one known load.

With an unloaded and a loaded run of the same trajectory (aligned: ``drive_runs``), the
difference of the motor currents isolates the load (docs/current.md):

    k ∘ (i_L − i_U) − ΔRNEA = Y_F(q, q̇, q̈) π,     π = (m, m c, I_F(m, c))

with Y_F the load regressor at frame F (``load_regressor``), ΔRNEA the arm's own torque
difference from the two runs' tracking, and the current offsets i₀ cancelled. The known mass
m fixes the scale (m and k are otherwise confounded: a load twice as heavy on gains twice as
strong gives the same currents); the unknowns are k (n), unless given h = m c (3), and the
load's rotational inertia about F's origin (6), fitted as a correction to a point mass's,
m(cᵀc·1 − ccᵀ) (a first pass with the point mass gives h; directions the motion does not
excite keep the point mass). Linear least squares over the samples, with Newey–West (HAC)
standard errors as the payload's (``hac``); the lag λ is refined within ±2 periods by the
fit itself.

A joint is calibrated when the load torques it (the RMS of its load torque at least
``SHARE`` of the largest joint's), the model explains its current difference (R² ≥
``EXPLAINED``) and its k is determined to ``PRECISION`` (one standard error, relative);
every other joint keeps its nominal gain and is refitted out. Checks: a loaded run whose
currents the load explains on no joint carries nothing visible; with nominal gains, a mass
whose fitted gains are on the whole (median ratio) more than ``CONTRADICTION`` times off
the nominal ones contradicts the data.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from ndo_pin.checks import finite_number, finite_vector
from ndo_pin.errors import InvalidInputError
from ndo_pin.logs import JointLog
from ndo_pin.logs.drive_gains import DriveGains
from ndo_pin.models.source import as_model
from ndo_pin.residual.alignment import _SPAN
from ndo_pin.residual.drive_runs import PairedRuns, paired_runs
from ndo_pin.residual.hac import hac_covariance
from ndo_pin.residual.load_regressor import load_regressors, point_inertia

__all__ = ["CONTRADICTION", "EXPLAINED", "PRECISION", "SHARE", "calibrate_drive_gains"]

SHARE = 0.05
EXPLAINED = 0.9
PRECISION = 0.005
CONTRADICTION = 1.5


def _run(model: pin.Model, log: Any, which: str) -> JointLog:
    if not isinstance(log, JointLog):
        raise InvalidInputError(f"expected the {which} run as a JointLog, got {type(log).__name__}")
    log = log.for_model(model)
    if log.current is None:
        raise InvalidInputError(
            f"{log.source}: expected motor currents [A] in the {which} run (columns"
            " current_<joint>, or an RTDE recording's actual_current), got none"
        )
    return log if log.dq is not None else log.with_velocity_from_positions()


def _nominal(nominal: Any, names: tuple[str, ...]) -> tuple[np.ndarray | None, np.ndarray]:
    """Nominal k [N·m/A] (or None) and the offsets i₀ [A] in the model's joint order."""
    if nominal is None:
        return None, np.zeros(len(names))
    if isinstance(nominal, DriveGains):
        ordered = nominal.for_joints(names, "nominal")
        return np.array(ordered.k), np.array(ordered.offset)
    k = np.broadcast_to(np.asarray(nominal, dtype=float), (len(names),))
    k = finite_vector("nominal [N·m/A]", k, len(names))
    if np.any(k <= 0):
        raise InvalidInputError(f"expected nominal gains > 0 [N·m/A], got {k.tolist()}")
    return k, np.zeros(len(names))


def _fit(pair: PairedRuns, Y: np.ndarray, lag: float, m: float, com, scale, joints) -> _Fit:
    """Least squares at one lag on the chosen joints (module docstring).

    A point-mass pass gives h; the load's inertia about the frame's origin is then fitted as
    a correction to that point mass's, directions the motion does not excite (singular
    value below ``_RCOND`` of the largest, columns scaled) left at the point mass.
    """
    current_u, arm = pair.unloaded(lag)
    di = (pair.current - current_u)[:, joints]
    n, nj = di.shape
    Yj = Y[:, joints]
    free = com is None
    gains = np.zeros((n, nj, nj))
    gains[:, np.arange(nj), np.arange(nj)] = di * scale[joints]
    moments = -Yj[:, :, 1:4] * 0.1  # h in units of 0.1 kg·m
    A = np.concatenate([gains, moments], axis=2) if free else gains
    h = np.zeros(3) if free else m * np.asarray(com)
    for _ in range(3 if free else 1):  # the point mass
        known = arm[:, joints] + m * Yj[:, :, 0] + Yj[:, :, 4:] @ point_inertia(h, m)
        if not free:
            known = known + Yj[:, :, 1:4] @ h
        x, *_ = np.linalg.lstsq(A.reshape(-1, A.shape[2]), known.reshape(-1), rcond=None)
        if free:
            h = 0.1 * x[nj:]
    prior = point_inertia(h, m)
    A = np.concatenate([A, -Yj[:, :, 4:] * 0.01], axis=2)  # ΔI in units of 0.01 kg·m²
    design = A.reshape(-1, A.shape[2])
    u, sigma, vt = np.linalg.svd(design, full_matrices=False)
    strong = sigma > _RCOND * sigma[0]
    x = vt[strong].T @ ((u[:, strong].T @ known.reshape(-1)) / sigma[strong])
    error = known.reshape(-1) - design @ x
    inverse = vt[strong].T @ np.diag(1.0 / sigma[strong] ** 2) @ vt[strong]
    if free:
        h = 0.1 * x[nj : nj + 3]
    inertia = prior + 0.01 * x[-6:]
    return _Fit(x[:nj] * scale[joints], h, inertia, error, design, inverse)


def _std(fit: _Fit, rows: int) -> np.ndarray:
    """Standard errors of the fitted (scaled) columns, Newey–West (``hac``)."""
    covariance = hac_covariance(fit.design, fit.error, fit.inverse, rows).covariance
    return np.sqrt(np.maximum(np.diag(covariance), 0.0))


class _Fit(NamedTuple):
    k: np.ndarray  # [N·m/A] of the joints fitted
    h: np.ndarray  # m c [kg·m]
    inertia: np.ndarray  # about the frame's origin, the last 6 dynamic parameters [kg·m²]
    error: np.ndarray  # residual [N·m], (n·j,)
    design: np.ndarray  # scaled columns, (n·j, c)
    inverse: np.ndarray  # (AᵀA)⁺ on the excited directions


_RCOND = 1e-3


def calibrate_drive_gains(
    model: pin.Model | str,
    unloaded: JointLog,
    loaded: JointLog,
    *,
    mass: float,
    frame: str,
    com: ArrayLike | None = None,
    nominal: DriveGains | ArrayLike | None = None,
    cutoff: float = 10.0,
) -> DriveGains:
    """Drive gains k [N·m/A] from an unloaded and a loaded run of the same trajectory.

    Args:
        model: the arm's model (the URDF, or an identified one); the load is at ``frame``.
        unloaded: a run of the trajectory carrying nothing, with motor currents.
        loaded: a run of the same trajectory carrying the known load (any start time and
            jitter: the runs are aligned), with motor currents.
        mass: the load's mass [kg], > 0.
        frame: the frame the load is rigidly fixed to.
        com: the load's centre of mass in the frame's axes [m], (3,); None: estimated.
        nominal: the maker's gains (``DriveGains`` or (n,) [N·m/A]): kept on the joints the
            load does not excite, and the check of a contradicting mass; their offsets i₀
            are kept (the difference of two runs cannot see them).
        cutoff: the zero-phase low-pass of velocities and currents [Hz].

    Returns:
        ``DriveGains`` with k, its standard errors, ``calibrated`` per joint, the load's
        mass, COM (given or estimated) and its standard error.

    Raises:
        InvalidInputError: bad arguments; runs without currents; runs of different
            trajectories; a loaded run that carries nothing the currents show; a mass the
            data contradict; a joint the load does not excite without a nominal gain.
    """
    model = as_model(model)
    if not isinstance(frame, str) or not model.existFrame(frame):
        raise InvalidInputError(
            f"expected frame as the name of a frame of the model, got {frame!r}"
        )
    m = finite_number("mass", mass, "[kg]")
    if m <= 0.0:
        raise InvalidInputError(f"expected a load mass > 0 [kg], got {mass!r}")
    if com is not None:
        com = finite_vector("com [m]", com, 3)
    cutoff = finite_number("cutoff", cutoff, "[Hz]")
    unloaded, loaded = _run(model, unloaded, "unloaded"), _run(model, loaded, "loaded")
    names = loaded.joint_names
    k_nominal, offset = _nominal(nominal, names)
    pair = paired_runs(model, unloaded, loaded, cutoff=cutoff)
    Y = load_regressors(model, model.getFrameId(frame), pair.q, pair.dq, pair.ddq)
    nv = model.nv
    if k_nominal is not None:
        scale = k_nominal
    else:  # any positive scale works; this one makes the columns of the order of the load's
        load = np.sqrt(np.mean((m * Y[:, :, 0]) ** 2, axis=0))
        change = np.sqrt(np.mean((pair.current - pair.unloaded(pair.lag)[0]) ** 2, axis=0))
        scale = np.where(change > 0, load / np.maximum(change, 1e-12), 1.0)
    joints = np.arange(nv)
    lags = pair.lag + pair.step * np.linspace(-_SPAN, _SPAN, 21)
    misfit = [np.linalg.norm(_fit(pair, Y, lag, m, com, scale, joints).error) for lag in lags]
    lag = float(lags[int(np.argmin(misfit))])
    fit = _fit(pair, Y, lag, m, com, scale, joints)
    k, std = fit.k, _std(fit, nv)
    k_std = std[:nv] * scale
    torque = m * Y[:, :, 0] + Y[:, :, 1:4] @ fit.h + Y[:, :, 4:] @ fit.inertia  # (n, nv)
    load_rms = np.sqrt(np.mean(torque**2, axis=0))
    error_rms = np.sqrt(np.mean(fit.error.reshape(-1, nv) ** 2, axis=0))
    explained = 1.0 - (error_rms / np.maximum(load_rms, 1e-12)) ** 2
    seen = (load_rms >= SHARE * load_rms.max()) & (explained >= EXPLAINED) & (k > 0)
    if not np.any(seen):
        best = int(np.argmax(explained))
        raise InvalidInputError(
            f"{loaded.source}: the loaded run carries nothing the currents show: a load of"
            f" {m:g} kg at {frame!r} explains at most {100 * max(explained[best], 0.0):.0f} % of"
            f" the current difference from the unloaded run on any joint ({names[best]!r});"
            " expected a load held during the whole run, the unloaded run without it"
        )
    if k_nominal is not None:
        ratio = float(np.median(k[seen] / k_nominal[seen]))
        if not 1.0 / CONTRADICTION <= ratio <= CONTRADICTION:
            raise InvalidInputError(
                f"a load mass of {m:g} kg contradicts the data: with it the gains come out"
                f" {ratio:.2f} times the nominal ones (expected {1 / CONTRADICTION:.2f}"
                f"–{CONTRADICTION:g}); with the nominal gains the load weighs about"
                f" {m / ratio:.3g} kg"
            )
    calibrated = seen & (k_std <= PRECISION * np.abs(k))
    if not np.all(calibrated):
        missing = [names[j] for j in np.flatnonzero(~calibrated)]
        if k_nominal is None:
            raise InvalidInputError(
                f"the load does not excite the joints {missing} enough to calibrate them, and no"
                " nominal gains were given to keep there: pass nominal=, or a trajectory that"
                " loads them"
            )
        joints = np.flatnonzero(calibrated)
        while True:  # fewer joints fix the COM less well: their σ grows, recheck it
            fit = _fit(pair, Y, lag, m, com, scale, joints)
            std = _std(fit, len(joints))
            precise = std[: len(joints)] * scale[joints] <= PRECISION * np.abs(fit.k)
            if np.all(precise) or not np.any(precise):
                break
            joints = joints[precise]
        calibrated = np.isin(np.arange(nv), joints)
        k, k_std = np.array(k_nominal, dtype=float), np.full(nv, np.nan)
        k[joints], k_std[joints] = fit.k, std[: len(joints)] * scale[joints]
    com_found = fit.h / m if com is None else com
    # m is known exactly: c = h/m carries h's error alone
    com_std = 0.1 * std[len(joints) : len(joints) + 3] / m if com is None else np.zeros(3)
    return DriveGains(
        names,
        k,
        offset,
        k_std=k_std,
        calibrated=tuple(bool(c) for c in calibrated),
        nominal=k_nominal,
        load_mass=m,
        load_com=com_found,
        load_com_std=com_std,
        frame=frame,
        source="calibration",
    )
