"""Unit mistakes a log can carry into a model, named by their likely cause.

A log in the wrong units is read without complaint (numbers are numbers) and gives answers
that are confidently wrong: positions in degrees make 100 N·m residuals, stamps in
milliseconds stretch a run a thousandfold, currents taken for torques shrink every
identified parameter by the torque constant. These checks compare a log with what a model
and a real arm's driver make plausible and warn (:class:`UnitWarning`), naming the column,
the values and the likely cause:

* positions far outside the joint limits (beyond them by more than ``_MARGIN`` of the range
  and 0.5 rad) that would fit inside as radians converted from degrees: "degrees?";
* a median sample period outside [20 µs, 0.2 s] (arm drivers publish at 5 Hz – 50 kHz;
  ``ndo_pin.logs.record`` 100 Hz – 1 kHz): "milliseconds?" above, "microseconds or
  nanoseconds?" below;
* torques whose least-squares ratio to the model's gravity torque G(q), on the joints that
  carry gravity, is below ``_CURRENT_RATIO``: "currents (A) rather than torques (N·m)?";
  above ``_SCALED_RATIO``: "another unit (N·cm, mN·m) or a scaled column?". ``identify``
  refuses a log above ``REFUSED_RATIO``: its fit would be no model of this robot, and the
  solver breaks on such numbers (×1e6: "infeasible"; ×1e200: Clarabel panics).

``JointLog.for_model`` runs the first two wherever a log meets a model; the torque check
needs the dynamics and is run by the stages that fit torques (``identify``, friction).
"""

from __future__ import annotations

import warnings

import numpy as np
import pinocchio as pin

from ndo_pin.errors import NdoWarning

__all__ = ["REFUSED_RATIO", "UnitWarning", "warn_implausible", "warn_torque_units"]

_MARGIN = 0.25  # of the joint range
_PERIOD = (2e-5, 0.2)  # [s]
_CURRENT_RATIO = 0.3
_SCALED_RATIO = 10.0
REFUSED_RATIO = 1e3
"""|logged torque / model gravity torque| above which ``identify`` refuses a log."""
_POSES = 50  # samples the torque check evaluates G(q) at


class UnitWarning(NdoWarning):
    """A log whose numbers look like another unit than the one expected (its likely cause named)."""


def _limits(model: pin.Model) -> list[tuple[int, str, float, float]]:
    rows, column = [], 0
    for j in range(1, model.njoints):
        joint = model.joints[j]
        if joint.nv != 1:
            column += joint.nv
            continue
        if joint.nq == 1:
            low = float(model.lowerPositionLimit[joint.idx_q])
            high = float(model.upperPositionLimit[joint.idx_q])
            if np.isfinite(low) and np.isfinite(high) and high - low < 1e3:
                rows.append((column, model.names[j], low, high))
        column += 1
    return rows


def warn_implausible(t: np.ndarray, q: np.ndarray, model: pin.Model, source: str) -> None:
    """Warn about positions in degrees and stamps in other units (module docstring).

    Args:
        t: time stamps [s], (N,).
        q: one position per joint in the model's velocity order [rad], (N, nv).
        model: the model the log is used with.
        source: the log's name, for the message.
    """
    if len(t) > 1:
        period = float(np.median(np.diff(t)))
        if period > _PERIOD[1]:
            _warn(
                f"{source}: a median sample period of {period:.4g} s ({1 / period:.3g} Hz),"
                " slower than arm drivers publish: time stamps in milliseconds? (pass the"
                " time unit when reading the log)"
            )
        elif 0.0 < period < _PERIOD[0]:
            _warn(
                f"{source}: a median sample period of {period:.3g} s ({1 / period:.3g} Hz),"
                " faster than arm drivers publish: time stamps in microseconds or"
                " nanoseconds? (pass the time unit when reading the log)"
            )
    if not len(q):
        return
    for column, name, low, high in _limits(model):
        values = q[:, column]
        margin = max(_MARGIN * (high - low), 0.5)
        lo, hi = float(np.min(values)), float(np.max(values))
        if lo >= low - margin and hi <= high + margin:
            continue
        fits = low - margin <= np.radians(lo) and np.radians(hi) <= high + margin
        cause = "positions in degrees?" if fits else "a unit or offset error?"
        _warn(
            f"{source}: joint {name!r} spans [{lo:.4g}, {hi:.4g}], far outside its limits"
            f" [{low:.4g}, {high:.4g}] rad: {cause}"
        )


def warn_torque_units(
    model: pin.Model, q_model: np.ndarray, tau: np.ndarray, source: str
) -> tuple[float, str] | None:
    """Warn when logged torques look like currents (far smaller than the model's gravity) or
    like another unit or a scaled column (far larger).

    Args:
        model: the model.
        q_model: Pinocchio configurations of some samples, (n, nq).
        tau: the logged torques at those samples [N·m], (n, nv).
        source: the log's name, for the message.

    Returns:
        (the least-squares ratio of the torques to G, a sentence saying so) on the joints
        that carry gravity, or None if no joint carries more than 1 N·m of it.
    """
    data = model.createData()
    pick = np.linspace(0, len(q_model) - 1, min(_POSES, len(q_model))).astype(int)
    G = np.array([pin.computeGeneralizedGravity(model, data, q_model[k]) for k in pick])
    loaded = np.sqrt(np.mean(G**2, axis=0))
    carrying = loaded > 0.2 * loaded.max() if loaded.max() > 1.0 else np.zeros(model.nv, bool)
    if not np.any(carrying):
        return None
    g, logged = G[:, carrying].ravel(), np.asarray(tau)[pick][:, carrying].ravel()
    ratio = float(g @ logged / (g @ g))
    largest = float(np.abs(logged).max()) or 1.0
    rms = largest * float(np.sqrt(np.mean((logged / largest) ** 2)))  # no overflow at 1e200
    said = (
        f"{source}: the logged torques are {ratio:.3g}× the model's gravity torque on the"
        f" joints that carry it ({rms:.3g} against {np.sqrt(np.mean(g**2)):.3g} N·m RMS)"
    )
    if 0.0 < ratio < _CURRENT_RATIO:
        _warn(
            f"{said}: currents (A) rather than torques (N·m)? (multiply by the torque"
            f" constant, about {1 / ratio:.3g} N·m/A here)"
        )
    elif _SCALED_RATIO < abs(ratio) <= REFUSED_RATIO:
        _warn(f"{said}: another unit (N·cm, mN·m) or a scaled column?")
    return ratio, said


def _warn(message: str) -> None:
    warnings.warn(message, UnitWarning, stacklevel=4)
