"""``detect_contacts``: events in the residual, which link was touched, and the wrench.

Once the model explains free motion (identified inertias, friction told to the observer),
the residual f̂ is noise plus whatever touches the robot. Per joint j a threshold T_j is
given, or set from a quiet segment (no contact) as T_j = k·RMS_j(f̂) with k = 6 by default
(for Gaussian noise a sample exceeds 6σ with probability 2e-9; the RMS about zero rather than
the standard deviation also counts any bias left in the quiet segment). An event starts at
the first sample where some |f̂_j| > T_j and lasts while some |f̂_j| > h·T_j (hysteresis
h = 0.5), so noise around the threshold does not split it; events shorter than
``min_duration`` are dropped.

Isolation: on a serial chain, a force on link i produces joint torque J_iᵀ w only in joints
1..i (joints after i do not move the contact point), so the most distal joint whose peak
|f̂_j| exceeds T_j bounds the contact: it is on that joint's link or beyond (a force whose
line passes through joint i's axis leaves joint i silent, which moves the bound towards the
base, never past the truth). With ``model``, ``log`` and ``frame``, the wrench at that
frame is estimated at the event's peak (``ndo_pin.estimate_wrench``, with its rank: which
wrench directions the joints could see there).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from ndo_pin.checks import finite_number
from ndo_pin.errors import InvalidInputError
from ndo_pin.logs import JointLog, configuration
from ndo_pin.wrench import WrenchEstimate, estimate_wrench

__all__ = ["Contact", "contact_thresholds", "detect_contacts"]


@dataclass(frozen=True, eq=False)
class Contact:
    """One contact event.

    Attributes:
        start: first sample above a threshold [s] (the detection time).
        end: last sample above the hysteresis level [s].
        peak_time: the sample where max_j |f̂_j|/T_j peaks [s].
        peak: per joint, f̂_j where |f̂_j| is largest within the event [N·m], (nv,).
        significant: per joint, whether its peak exceeds its threshold, (nv,).
        joint: index (velocity order) of the most distal significant joint.
        joint_name: its name: the contact is on the link it moves, or beyond.
        wrench: the wrench at the chosen frame at the peak, or None if not asked.
    """

    start: float
    end: float
    peak_time: float
    peak: np.ndarray
    significant: tuple[bool, ...]
    joint: int
    joint_name: str
    wrench: WrenchEstimate | None

    def __post_init__(self) -> None:
        self.peak.flags.writeable = False

    @property
    def duration(self) -> float:
        """end − start [s]."""
        return self.end - self.start


def _series(estimate: Any) -> tuple[np.ndarray, np.ndarray]:
    try:
        t = np.asarray(estimate.t, dtype=float)
        f_hat = np.asarray(estimate.f_hat, dtype=float)
    except AttributeError:
        raise InvalidInputError(
            f"expected an Estimate with t and f_hat, got {type(estimate).__name__}"
        ) from None
    if t.ndim != 1 or f_hat.ndim != 2 or len(f_hat) != len(t) or len(t) < 2:
        raise InvalidInputError(
            f"expected t (N,) and f_hat (N, nv) with N >= 2, got {t.shape} and {f_hat.shape}"
        )
    return t, f_hat


def contact_thresholds(estimate: Any, quiet: tuple[float, float], k: float = 6.0) -> np.ndarray:
    """T_j = k·RMS_j(f̂) over the quiet segment [t0, t1] [N·m], (nv,)."""
    t, f_hat = _series(estimate)
    if not (isinstance(quiet, tuple | list) and len(quiet) == 2):
        raise InvalidInputError(f"expected quiet as (t0, t1) [s], got {quiet!r}")
    inside = (t >= quiet[0]) & (t <= quiet[1])
    if inside.sum() < 10:
        raise InvalidInputError(
            f"expected at least 10 samples in the quiet segment {tuple(quiet)} s, got"
            f" {int(inside.sum())} (the estimate spans {t[0]:.3g} to {t[-1]:.3g} s)"
        )
    if finite_number("k", k) <= 0:
        raise InvalidInputError(f"expected k > 0, got {k!r}")
    return k * np.sqrt(np.mean(f_hat[inside] ** 2, axis=0)) + 1e-12


def detect_contacts(
    estimate: Any,
    *,
    threshold: float | ArrayLike | None = None,
    quiet: tuple[float, float] | None = None,
    k: float = 6.0,
    hysteresis: float = 0.5,
    min_duration: float = 0.005,
    model: pin.Model | None = None,
    log: JointLog | None = None,
    frame: str | None = None,
    joint_names: tuple[str, ...] | None = None,
) -> list[Contact]:
    """Find contact events in a residual.

    Args:
        estimate: an ``Estimate`` (or anything with ``t`` (N,) [s] and ``f_hat`` (N, nv)
            [N·m]).
        threshold: T per joint [N·m], a number or (nv,); or None to use ``quiet``.
        quiet: (t0, t1) [s], a segment without contact to set T_j = k·RMS_j.
        k: the multiple of the quiet RMS.
        hysteresis: h in (0, 1]: an event lasts while some |f̂_j| > h·T_j.
        min_duration: shorter events are dropped [s].
        model, log, frame: to estimate the wrench at ``frame`` at each event's peak (q from
            the log sample nearest the peak); all three or none.
        joint_names: names for ``joint_name``; else the estimate's, the model's or joint_j.

    Returns:
        The events, in time order.

    Raises:
        InvalidInputError: neither or both of threshold and quiet, bad values or shapes.
    """
    t, f_hat = _series(estimate)
    nv = f_hat.shape[1]
    if (threshold is None) == (quiet is None):
        raise InvalidInputError(
            "expected exactly one of threshold= (N·m per joint) or quiet=(t0, t1) [s]"
        )
    if threshold is None:
        limit = contact_thresholds(estimate, quiet, k)
    else:
        limit = np.broadcast_to(np.asarray(threshold, dtype=float), (nv,)).copy()
        if not np.all(np.isfinite(limit) & (limit > 0)):
            raise InvalidInputError(f"expected thresholds > 0 [N·m], got {limit.tolist()}")
    if not (0.0 < finite_number("hysteresis", hysteresis) <= 1.0):
        raise InvalidInputError(f"expected hysteresis in (0, 1], got {hysteresis!r}")
    wrench_args = (model, log, frame)
    if any(a is not None for a in wrench_args) and any(a is None for a in wrench_args):
        raise InvalidInputError("expected model, log and frame together (for the wrench)")
    if joint_names is None:
        joint_names = getattr(estimate, "joint_names", None)
    if joint_names is None and model is not None:
        joint_names = tuple(model.names[1:])
    if joint_names is None:
        joint_names = tuple(f"joint_{j + 1}" for j in range(nv))
    if log is not None:
        log = log.for_model(model)
        positions = configuration(model, log.q)

    ratio = np.abs(f_hat) / limit
    above, holding = np.any(ratio > 1.0, axis=1), np.any(ratio > hysteresis, axis=1)
    events, cursor = [], 0
    while True:
        starts = np.flatnonzero(above[cursor:])
        if len(starts) == 0:
            break
        first = cursor + int(starts[0])
        stops = np.flatnonzero(~holding[first:])
        last = first + int(stops[0]) - 1 if len(stops) else len(t) - 1
        cursor = last + 1
        if t[last] - t[first] < min_duration:
            continue
        window = slice(first, last + 1)
        strongest = np.argmax(np.abs(f_hat[window]), axis=0)
        peak = f_hat[window][strongest, np.arange(nv)]
        significant = np.abs(peak) > limit
        joint = int(np.flatnonzero(significant)[-1])
        peak_index = first + int(np.argmax(ratio[window].max(axis=1)))
        wrench = None
        if model is not None:
            nearest = int(np.argmin(np.abs(log.t - t[peak_index])))
            wrench = estimate_wrench(model, positions[nearest], f_hat[peak_index], frame)
        events.append(
            Contact(
                float(t[first]),
                float(t[last]),
                float(t[peak_index]),
                peak,
                tuple(bool(s) for s in significant),
                joint,
                str(joint_names[joint]),
                wrench,
            )
        )
    return events
