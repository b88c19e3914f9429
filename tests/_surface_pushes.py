"""A truth for contact localization (issue 23): franky-sim's FR3 in MuJoCo pushed at random
points of its collision meshes (ndo_pin.sim.surface_pushes), localized from the residual of
an *identified* model, scored per link.

The plant: franky-sim's fr3.xml with its bodies' masses × U(0.9, 1.1) and centres of mass
moved by U(−1, 1) cm per axis (seed 1), so the nominal URDF is off by up to 0.27 N·m RMS on
a joint over free motion. The model: ``ndo_pin.identify`` (inertias; no friction or rotor
inertia, the recorded torque is link side) on 20 s of the plant tracking a multisine about
the first pose, which brings that to ≤ 0.02 N·m. Pushes: on each link 10–25 N inside a cone of
0.45 (the candidates' is 0.5) about the inward normal, ramped over 80 ms, held 0.3 s, at
points sampled from the meshes apart from the candidates (4.3 mm spacing against 1 cm),
while a joint impedance holds the pose. The residual: a momentum observer (K = 45) on the
identified model; events: ``detect_contacts`` with the first 0.45 s as the quiet window;
σ per joint: the window's standard deviation (at least 0.01 N·m, ``residual_sigma``); each event is
``localize_event``'d between its start and end, tared by the detector's tare.
"""

from __future__ import annotations

import warnings
from functools import lru_cache
from typing import NamedTuple

import numpy as np

import ndo_pin
from ndo_pin.contact import contact_surfaces, localize_event, residual_sigma
from ndo_pin.contact.source import franky_sim_fr3
from ndo_pin.logs import JointLog
from ndo_pin.residual import detect_contacts
from ndo_pin.sim import MultiSineReference
from ndo_pin.sim.surface_pushes import FR3_FINGERS, fr3_mujoco, random_pushes, record_pushes

LINKS = (*(f"fr3_link{i}" for i in range(1, 8)), "fr3_hand")
POSES = (
    (0.0, -0.5, 0.0, -2.2, 0.0, 1.8, 0.8),
    (0.6, 0.2, -0.4, -1.6, 0.4, 2.2, -0.5),
    (-0.8, -0.2, 0.5, -2.5, -0.3, 1.3, 0.3),
)
QUIET = (0.05, 0.45)  # [s]: the first push starts at 0.5 s


class Scored(NamedTuple):
    """One push: its link; found (an event overlapped it); the estimate's link (None:
    unobservable); point error [m]; force magnitude error (relative); direction error
    [deg]; whether the truth is within 1 cm of the consistent set; the first consistent
    link; the spread [m]."""

    link: str
    found: bool
    named: str | None
    point: float
    magnitude: float
    direction: float
    in_set: bool
    first: str | None
    spread: float


def _log(nominal, recording) -> JointLog:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # nothing to clean; the warnings would say so
        return JointLog.from_arrays(recording.t, recording.q, recording.tau, dq=recording.dq,
                                    joint_names=nominal.names[1:])  # fmt: skip


@lru_cache(maxsize=1)
def arm():
    """(nominal model, MuJoCo plant, identified model)."""
    nominal = ndo_pin.load_model(str(franky_sim_fr3()), lock_joints=FR3_FINGERS)
    plant = fr3_mujoco(perturb=0.1, seed=1)
    rng = np.random.default_rng(0)
    amplitude = np.full((7, 3), 0.15)
    amplitude[:, 1:] = 0.07
    frequency = np.array([[0.11, 0.23, 0.37]]) * rng.uniform(0.8, 1.25, (7, 1))
    phase = rng.uniform(0.0, 2 * np.pi, (7, 3))
    reference = MultiSineReference(
        POSES[0], tuple(map(tuple, amplitude)), tuple(map(tuple, frequency)),
        tuple(map(tuple, phase)),
    )  # fmt: skip
    free = record_pushes(nominal, plant, reference.sample(0.0)[0], (), reference=reference,
                         duration=20.0)  # fmt: skip
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # some parameters are not excited: kept near the URDF
        identified = ndo_pin.identify(nominal, _log(nominal, free), friction=None,
                                      armature=False).model  # fmt: skip
    return nominal, plant, identified


def _score(push, point, force, event) -> Scored:
    if event.link is None:
        errors = (np.nan, np.nan, np.nan)
    else:
        k = int(np.argmin(np.abs(event.samples.t - (push.start + push.rise + 0.5 * push.hold))))
        F = event.samples.force[k]
        cos = F @ force / (np.linalg.norm(F) * np.linalg.norm(force))
        errors = (
            float(np.linalg.norm(event.samples.point[k] - point)),
            float(abs(np.linalg.norm(F) / np.linalg.norm(force) - 1.0)),
            float(np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))),
        )
    in_set = bool(np.min(np.linalg.norm(event.consistent - point, axis=1)) <= 0.01)
    return Scored(push.link, True, event.link, *errors, in_set, event.consistent_links[0],
                  event.spread)  # fmt: skip


def run(per_link: int, seed: int = 5, model: str = "identified", poses=POSES):
    """[(Scored, EventLocalization or None, (t, q, residual, sigma) of the event)] for
    ``per_link`` pushes per link at every pose."""
    nominal, plant, identified = arm()
    used = identified if model == "identified" else nominal
    truth = contact_surfaces(nominal, spacing=0.0043)
    surfaces = contact_surfaces(nominal)
    rng = np.random.default_rng(seed)
    out = []
    for number, q0 in enumerate(poses):
        pushes = random_pushes(truth, LINKS, per_link, rng)
        recording = record_pushes(nominal, plant, q0, pushes, seed=number)
        log = _log(nominal, recording)
        estimate = ndo_pin.estimate(ndo_pin.MomentumObserver(used), log)
        quiet = (estimate.t >= QUIET[0]) & (estimate.t <= QUIET[1])
        sigma = residual_sigma(estimate.f_hat[quiet])
        events = detect_contacts(estimate, quiet=QUIET)
        for n, push in enumerate(pushes):
            overlapping = [e for e in events if e.start < push.end and e.end > push.start]
            if not overlapping:
                out.append((Scored(push.link, False, None, *(np.nan,) * 3, False, None,
                                   np.nan), None, None))  # fmt: skip
                continue
            event = max(overlapping, key=lambda e: e.end - e.start)
            rows = (estimate.t >= event.start) & (estimate.t <= event.end)
            t = estimate.t[rows]
            q = log.q[np.searchsorted(log.t, t)]
            residual = estimate.f_hat[rows] - event.tare
            found = localize_event(used, q, residual, sigma=sigma, surfaces=surfaces, t=t)
            scored = _score(push, recording.point[n], recording.force[n], found)
            out.append((scored, found, (t, q, residual, sigma, recording.point[n])))
    return out


def table(rows: list[Scored]) -> dict[str, dict[str, float]]:
    """Per link (and "3-hand"): n, found, right (link), named (first consistent link),
    point median / p90 [m], magnitude and direction medians, in_set, spread median."""
    out = {}
    groups = {link: [r for r in rows if r.link == link] for link in LINKS}
    groups["3-hand"] = [r for r in rows if r.link not in LINKS[:2]]
    for name, group in groups.items():
        point = np.array([r.point for r in group])
        ok = np.isfinite(point)

        def med(x):
            x = np.asarray(x, float)
            return float(np.nanmedian(x)) if np.isfinite(x).any() else np.nan

        out[name] = {
            "n": len(group),
            "found": np.mean([r.found for r in group]),
            "right": np.mean([r.named == r.link for r in group]),
            "named": np.mean([r.first == r.link for r in group]),
            "point": med(point),
            "p90": float(np.percentile(point[ok], 90)) if ok.any() else np.nan,
            "magnitude": med([r.magnitude for r in group]),
            "direction": med([r.direction for r in group]),
            "in_set": np.mean([r.in_set for r in group]),
            "spread": med([r.spread for r in group]),
        }
    return out


def format_table(scores: dict[str, dict[str, float]]) -> str:
    """The table as Markdown rows."""
    lines = ["| link | n | found | right link | first consistent | point median / p90 [cm]"
             " | force magnitude | direction [°] | truth ≤ 1 cm of set | spread [cm] |",
             "|---|---|---|---|---|---|---|---|---|---|"]  # fmt: skip
    for name, s in scores.items():
        lines.append(
            f"| {name} | {s['n']} | {100 * s['found']:.0f} % | {100 * s['right']:.0f} % |"
            f" {100 * s['named']:.0f} % | {100 * s['point']:.1f} / {100 * s['p90']:.1f} |"
            f" {100 * s['magnitude']:.1f} % | {s['direction']:.1f} | {100 * s['in_set']:.0f} % |"
            f" {100 * s['spread']:.1f} |"
        )
    return "\n".join(lines)
