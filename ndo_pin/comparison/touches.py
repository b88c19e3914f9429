"""The observers on a real Panda's touches: touches found and their delay at one false-alarm
count, and the residual's noise where nothing touches the arm.

The data are the five vendored trials of tests/data/panda_touches (a person touching one link
of a Panda that holds a pose; README there): 100 Hz of new states, link-side torque sensors
as τ, no free motion. Each observer runs over each trial on the nominal model
(``estimate``), then ``detect_contacts`` with its quiet window on the trial's first second
(from ``QUIET_FROM``, after the observers' start), its other settings at their defaults
(the 0.4 N·m floor among them), and the multiplier k of its thresholds swept from the
default 6 up: for each observer the smallest k of ``KS`` with at most ``false_alarms``
events away from every touch over all trials is kept, so the observers are compared at the same
false-alarm count. An event belongs to a touch if it starts within ``MARGIN`` of the glove's
span; the delay is its start minus the glove's. The quiet residual is f̂ minus its mean over
the samples at least ``MARGIN`` from every touch, after the first second: RMS per joint.
"""

from __future__ import annotations

import gzip
import warnings
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from ndo_pin.estimation import estimate
from ndo_pin.logs.joint_log import JointLog
from ndo_pin.observers.base import ObserverFactory
from ndo_pin.residual.contacts import detect_contacts

__all__ = ["KS", "TouchScore", "TouchTrial", "read_touch_trial", "touch_comparison"]

QUIET_FROM, QUIET_TO = 0.3, 1.0  # [s]
MARGIN = 0.25  # [s]
KS = tuple(float(k) for k in np.round(6.0 * 2.0 ** (np.arange(16) / 4.0), 2))
"""k from the detector's default 6 up, by factors of 2^¼."""
JOINTS = tuple(f"panda_joint{i}" for i in range(1, 8))


class TouchTrial(NamedTuple):
    """One trial: log (JointLog, the driver's repeats dropped) and touches (n, 2) [s], the
    glove's spans on the log's clock."""

    log: JointLog
    touches: np.ndarray


class TouchScore(NamedTuple):
    """One observer over all trials at its chosen k.

    Attributes:
        k: the threshold multiplier kept (``KS``); NaN if none reached the alarm count.
        found: touches with an event; total: touches in all trials.
        false_alarms: events away from every touch.
        delay_median, delay_max: of the found touches [s].
        quiet_rms: RMS of the quiet residual per joint, averaged over trials [N·m], (nv,).
    """

    k: float
    found: int
    total: int
    false_alarms: int
    delay_median: float
    delay_max: float
    quiet_rms: np.ndarray


def read_touch_trial(path: str | Path) -> TouchTrial:
    """Read one trial file (``<name>.csv.gz`` of tests/data/panda_touches)."""
    with gzip.open(path, "rt") as stream:
        header = stream.readline().strip().split(",")
        table = np.loadtxt(stream, delimiter=",")
    col = {h: i for i, h in enumerate(header)}

    def block(prefix: str) -> np.ndarray:
        return table[:, [col[f"{prefix}{j}"] for j in range(7)]]

    t = table[:, col["time"]]
    edges = np.diff(np.concatenate([[0], (table[:, col["label"]] > 0.5).astype(int), [0]]))
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the repeats and stamps a real driver leaves
        log = JointLog.from_arrays(
            t, block("q"), block("tau_J"), dq=block("dq"), joint_names=JOINTS
        )
    return TouchTrial(log, np.column_stack([t[starts], t[ends]]))


def _score(events, touches: np.ndarray) -> tuple[list[float], int]:
    delays, alarms = [np.inf] * len(touches), 0
    for event in events:
        inside = (event.start >= touches[:, 0] - MARGIN) & (event.start <= touches[:, 1] + MARGIN)
        if not inside.any():
            alarms += 1
        for i in np.flatnonzero(inside):
            delays[i] = min(delays[i], event.start - touches[i, 0])
    return delays, alarms


def _quiet_rms(t: np.ndarray, f_hat: np.ndarray, touches: np.ndarray) -> np.ndarray:
    near = np.zeros(len(t), dtype=bool)
    for start, end in touches:
        near |= (t >= start - MARGIN) & (t <= end + MARGIN)
    quiet = f_hat[(t >= QUIET_TO) & ~near]
    return np.sqrt(np.mean((quiet - quiet.mean(axis=0)) ** 2, axis=0))


def touch_comparison(
    observers: Mapping[str, ObserverFactory],
    trials: Sequence[TouchTrial],
    model: pin.Model,
    false_alarms: int = 0,
    ks: Sequence[float] = KS,
) -> dict[str, TouchScore]:
    """Label -> score of each observer over the trials (module docstring).

    Args:
        observers: label -> factory of an observer on ``model``.
        trials: the trials (``read_touch_trial``).
        model: the nominal Panda (seven joints named ``panda_joint1..7``).
        false_alarms: the alarm count every observer is held to.
        ks: the threshold multipliers tried, increasing.
    """
    scores = {}
    total = sum(len(trial.touches) for trial in trials)
    for label, make in observers.items():
        runs = [estimate(make(model), trial.log) for trial in trials]
        rms = np.mean(
            [_quiet_rms(r.t, r.f_hat, tr.touches) for r, tr in zip(runs, trials, strict=True)],
            axis=0,
        )
        best = TouchScore(np.nan, 0, total, -1, np.nan, np.nan, rms)
        for k in ks:
            delays, alarms = [], 0
            for run, trial in zip(runs, trials, strict=True):
                events = detect_contacts(run, quiet=(QUIET_FROM, QUIET_TO), k=k)
                found, extra = _score(events, trial.touches)
                delays += found
                alarms += extra
            if alarms <= false_alarms:
                hits = np.array([d for d in delays if np.isfinite(d)])
                median = float(np.median(hits)) if hits.size else np.nan
                top = float(hits.max()) if hits.size else np.nan
                best = TouchScore(float(k), int(hits.size), total, alarms, median, top, rms)
                break
        scores[label] = best
    return scores
