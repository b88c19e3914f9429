"""``detect_contacts``: events in the residual, which link was touched, and the wrench.

Once the model explains the arm's motion (or the arm is held still), the residual f̂ is a
static model error plus noise plus whatever touches the robot. ``detect_contacts`` runs the
streaming ``ContactDetector`` (``ndo_pin.residual.detector``) over an estimate, so the
offline events are exactly those a robot's loop sees live: f̂ through a one-sample
first-order filter (the observer's per-sample velocity noise), tare and thresholds from a
quiet window (``ndo_pin.residual.thresholds``: the window's mean; k·std about its trend,
floors), hysteresis relative to each joint's threshold, re-taring when the residual settles
on a new level after a touch (stiction), ``min_duration``.

Isolation: on a serial chain, a force on link i produces joint torque J_iᵀ w only in joints
1..i (joints after i do not move the contact point), so the most distal joint whose peak
|f̂_j − μ_j|/T_j at the event's strongest sample exceeds 1 and half the largest ratio (the
joints beyond, held by their friction, take up part of a touch as the arm swings) bounds it: it
is on that joint's link or beyond (a force whose line passes through joint i's axis leaves
joint i silent, which moves the bound towards the base, never past the truth). With
``model``, ``log`` and ``frame``, the wrench at that frame is estimated at the event's peak
from the tared residual (``ndo_pin.estimate_wrench``, with its rank: which wrench directions
the joints could see).
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Sequence
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from ndo_pin.errors import InvalidInputError
from ndo_pin.logs import JointLog, configuration
from ndo_pin.models.source import as_model
from ndo_pin.residual import detector as _detector
from ndo_pin.residual.detector import ContactDetector
from ndo_pin.residual.event import Contact
from ndo_pin.residual.localized import localize_contacts, quiet_noise, quiet_span
from ndo_pin.residual.thresholds import (
    FLOOR,
    MIN_QUIET_SAMPLES,
    QUIET,
    RELATIVE_FLOOR,
    K,
)
from ndo_pin.wrench import estimate_wrench

__all__ = ["Contact", "contact_thresholds", "detect_contacts"]


def _series(estimate: Any) -> tuple[np.ndarray, np.ndarray]:
    try:
        t, f_hat = estimate.t, estimate.f_hat
    except AttributeError:
        raise InvalidInputError(
            f"expected an Estimate with t and f_hat, got {type(estimate).__name__}"
        ) from None
    try:
        t, f_hat = np.asarray(t, dtype=float), np.asarray(f_hat, dtype=float)
    except (TypeError, ValueError):
        raise InvalidInputError("expected t and f_hat of the estimate as real numbers") from None
    if t.ndim != 1 or f_hat.ndim != 2 or len(f_hat) != len(t) or len(t) < 2:
        raise InvalidInputError(
            f"expected t (N,) and f_hat (N, nv) with N >= 2, got {t.shape} and {f_hat.shape}"
        )
    step = np.diff(t)
    if not np.all(step > 0):
        i = int(np.flatnonzero(~(step > 0))[0])
        raise InvalidInputError(
            f"expected increasing t [s] in the estimate, got t[{i + 1}] = {t[i + 1]!r} after"
            f" t[{i}] = {t[i]!r}"
        )
    bad = ~np.isfinite(f_hat)
    if bad.any():
        i, j = (int(x[0]) for x in np.nonzero(bad))
        raise InvalidInputError(
            f"expected finite f_hat, got {float(f_hat[i, j])!r} at sample {i} (t = {t[i]:.6g} s),"
            f" joint {j + 1}"
        )
    return t, f_hat


def _run(t: np.ndarray, f_hat: np.ndarray, detector: ContactDetector) -> ContactDetector:
    update = detector.update
    for time, row in zip(t.tolist(), f_hat, strict=True):
        update(time, row)
    detector.finish()
    return detector


def contact_thresholds(
    estimate: Any,
    quiet: float | tuple[float, float] = QUIET,
    k: float = K,
    *,
    floor: float = FLOOR,
    relative_floor: float = RELATIVE_FLOOR,
    threshold: float | ArrayLike | None = None,
    smooth: float | str | None = _detector.AUTO,
) -> np.ndarray:
    """T per joint [N·m], (nv,), from the quiet window: max(k·std, floors, ``threshold``).

    Args:
        estimate: an ``Estimate`` (``t`` (N,) [s], ``f_hat`` (N, nv) [N·m]).
        quiet: a duration [s] from the first sample, or (t0, t1) [s].
        k, floor, relative_floor, threshold, smooth: as ``detect_contacts``.
    """
    t, f_hat = _series(estimate)
    detector = ContactDetector(
        f_hat.shape[1], quiet=quiet, threshold=threshold, k=k, floor=floor,
        relative_floor=relative_floor, smooth=smooth,
    )  # fmt: skip
    for time, row in zip(t.tolist(), f_hat, strict=True):
        detector.update(time, row)
        if detector.ready:
            return detector.thresholds
    raise InvalidInputError(_short_window(quiet, t))


def _short_window(quiet: object, t: np.ndarray) -> str:
    return (
        f"expected at least {MIN_QUIET_SAMPLES} samples in the quiet window {quiet!r} [s] and"
        f" a sample after it, in an estimate from {t[0]:.6g} to {t[-1]:.6g} s"
    )


def detect_contacts(
    estimate: Any,
    *,
    threshold: float | ArrayLike | None = None,
    quiet: float | tuple[float, float] | None = None,
    smooth: float | str | None = _detector.AUTO,
    k: float = K,
    floor: float = FLOOR,
    relative_floor: float = RELATIVE_FLOOR,
    hysteresis: float = _detector.HYSTERESIS,
    settle: float = _detector.SETTLE,
    release: float = _detector.RELEASE,
    hold: float = _detector.HOLD,
    track: float | str | None = _detector.AUTO,
    min_duration: float = _detector.MIN_DURATION,
    significance: float = _detector.SIGNIFICANCE,
    model: pin.Model | str | os.PathLike | None = None,
    log: JointLog | None = None,
    frame: str | None = None,
    joint_names: Sequence[str] | None = None,
    localize: bool | Any = False,
) -> list[Contact]:
    """Find contact events in a residual: ``ContactDetector`` run over the estimate.

    The textbook rule is the core: an event starts where some |f̂_j − μ_j| > T_j and lasts
    while some |f̂_j − μ_j| > h·T_j. What the other steps add, and when to turn them off:

    * ``smooth`` (one sample): takes a momentum observer's per-sample velocity noise to 0.68
      of its spread, so learned thresholds (k·σ) are lower; it also lowers a short spike's
      peak. On by default when the quiet window sets the thresholds; off with a given
      ``threshold`` (then it only lowers weak touches' peaks).
    * ``settle``/``release``/``hold``: friction at standstill keeps an offset after a touch
      (up to ~0.8 N·m on a real Panda) that never falls under h·T; the event ends where the
      residual holds a level, which becomes the tare. Without it such an event lasts into
      the next touch, which is then not found. Raise ``hold`` for touches held still longer
      than 1 s (a longer one is taken as a new offset).
    * ``track``: between events the tare follows slow drifts (settling, temperature). It
      follows every sample under T, touches too: a train of weak touches of one sign lifts
      the tare (a real Panda's 16 link-2 touches at T = 3 N·m: joint 2's tare 0 → 0.87 N·m
      and none found). On by default when the quiet window sets the thresholds (a few
      tenths of a N·m, far under the touches); off with a given ``threshold``; turn it off
      when touches come close to T and often, on when the residual drifts.
    * ``min_duration`` and three samples at least: one noisy sample above T is no event.

    With a ``threshold`` and those defaults it is the textbook rule plus settling: alone, on
    the residual as it is (subtract a tare first); with ``quiet``, tared on the window, T
    the larger of the given and the learned thresholds. On a real Panda's 77 touches it
    finds what the textbook rule finds at T = 1, 2, 3 N·m, with no more false alarms
    (``tests/test_panda_touches.py``, docs/identification.md §6).

    Args:
        estimate: an ``Estimate`` (or anything with ``t`` (N,) [s] increasing and ``f_hat``
            (N, nv) [N·m] finite).
        threshold: T per joint [N·m], a number or (nv,). Alone: fixed thresholds on the
            untared residual. With ``quiet``: a floor under the learned thresholds.
        quiet: the contact-free window: a duration [s] from the first sample or (t0, t1)
            [s]; the first ``QUIET`` = 1 s if neither it nor ``threshold`` is given. Tare
            and thresholds come from it; events are looked for after it.
        smooth: time constant [samples] of the first-order filter on f̂ before the window
            and every test (``ndo_pin.residual.detector``; ``peak`` is of the filtered f̂);
            ``None`` to use f̂ as it is; ``"auto"``: 1, or None with a ``threshold``.
        k: the multiple of the window's standard deviation about its trend line.
        floor: least threshold [N·m].
        relative_floor: least threshold as a fraction of the joint's |tare|.
        hysteresis: h in (0, 1]: an event lasts while some |f̂_j − μ_j| > h·T_j.
        settle: an event also ends when the residual holds one level for ``settle`` [s]
            below ``release`` × its largest peak (any level once the event is ``hold`` [s]
            old); that level is the new tare.
        release: see ``settle``: the fraction of the event's largest peak.
        hold: see ``settle``: the age [s] after which any level ends the event.
        track: time constant [s] of the tare's drift tracking between events (None: off;
            ``"auto"``: 0.25 s, or off with a ``threshold``).
        min_duration: shorter events are dropped [s].
        significance: for isolation a joint's |f̂_j − μ_j|/T_j at the event's strongest
            sample must exceed 2 and this fraction of the largest ratio there.
        model: to estimate the wrench at ``frame`` at each event's peak (q from the log
            sample nearest the peak), with ``log`` and ``frame``: all three or none; a
            ``pinocchio.Model``, a robot name or a URDF path.
        log: the log the estimate was computed from (see ``model``).
        frame: the frame of the wrench (see ``model``).
        joint_names: names for ``joint_name``; else the estimate's, the model's or joint_j.
        localize: where on the arm each event was (``ndo_pin.residual.localized``: link,
            point, force, misfit and spread of each ``Contact``): True for the model's own
            surfaces (``ndo_pin.contact.contact_surfaces``), or the ``ContactSurfaces`` to
            use; needs ``model`` and ``log`` (``frame`` only for the wrench).

    Returns:
        The events, in time order (an event still open at the end ends at the last sample).

    Raises:
        InvalidInputError: bad values, shapes or types (the message names the argument).
        NdoError: ``localize`` on a model whose geometry cannot be resolved.
    """
    t, f_hat = _series(estimate)
    nv = f_hat.shape[1]
    if threshold is None and quiet is None:
        quiet = QUIET
    wrench_args = (model, log, frame)
    surfaces = None if isinstance(localize, bool) else localize
    if surfaces is not None and not hasattr(surfaces, "links"):
        raise InvalidInputError(
            f"expected localize as True, False or ContactSurfaces, got {localize!r:.80}"
        )
    localize = localize is not False
    if localize and (model is None or log is None):
        raise InvalidInputError(
            "expected model and log with localize=True (the contact is placed on the model's"
            f" surfaces at the log's positions), got model={type(model).__name__},"
            f" log={type(log).__name__}"
        )
    if not localize and any(a is not None for a in wrench_args) and frame is None:
        raise InvalidInputError("expected model, log and frame together (for the wrench)")
    if any(a is not None for a in wrench_args) and (model is None or log is None):
        raise InvalidInputError("expected model, log and frame together (for the wrench)")
    if model is not None:
        if localize and surfaces is None and isinstance(model, str | os.PathLike):
            from ndo_pin.contact import contact_surfaces  # of the URDF itself, meshes and all

            surfaces = contact_surfaces(model)
        model = as_model(model)
        if not isinstance(log, JointLog):
            raise InvalidInputError(f"expected log as a JointLog, got {type(log).__name__}")
        if frame is not None and not (isinstance(frame, str) and model.existFrame(frame)):
            raise InvalidInputError(f"expected frame as a frame of the model, got {frame!r}")
        if model.nv != nv:
            raise InvalidInputError(
                f"expected a model with nv = {nv} like f_hat, got nv = {model.nv}"
            )
    if joint_names is None:
        joint_names = getattr(estimate, "joint_names", None)
    if joint_names is None and model is not None:
        joint_names = tuple(model.names[1:])
    detector = ContactDetector(
        nv, quiet=quiet, threshold=threshold, smooth=smooth, k=k, floor=floor,
        relative_floor=relative_floor, hysteresis=hysteresis, settle=settle, release=release,
        hold=hold, track=track, min_duration=min_duration, significance=significance,
        joint_names=joint_names,
    )  # fmt: skip
    if not _run(t, f_hat, detector).ready:
        raise InvalidInputError(_short_window(quiet, t))
    events = list(detector.events)
    if model is None:
        return events
    log = log.for_model(model)
    if localize:
        sigma = None if quiet is None else quiet_noise(t, f_hat, quiet_span(quiet, t))
        events = localize_contacts(model, log, t, f_hat, events, sigma, surfaces)
    if frame is None:
        return events
    positions = configuration(model, log.q)
    found = []
    for event in events:
        at = int(np.searchsorted(t, event.peak_time))
        nearest = int(np.argmin(np.abs(log.t - event.peak_time)))
        wrench = estimate_wrench(model, positions[nearest], f_hat[at] - event.tare, frame)
        found.append(dataclasses.replace(event, wrench=wrench))
    return found
