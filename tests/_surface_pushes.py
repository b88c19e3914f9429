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
while a joint impedance holds the pose. The residual: a momentum observer (K = 20) on the
identified model; events: ``detect_contacts`` with the first 0.45 s as the quiet window;
σ per joint: the window's standard deviation (``residual_sigma``: at least a fifth of the
largest); each event is ``localize_event``'d between its start and end, tared by the
detector's tare.
"""

from __future__ import annotations

import warnings
from functools import lru_cache
from typing import NamedTuple

import numpy as np
from _reach import posed_mesh, reachable

import ndo_pin
from ndo_pin.contact import contact_surfaces, localize_event, residual_sigma
from ndo_pin.contact.source import franky_sim_fr3
from ndo_pin.logs import JointLog
from ndo_pin.residual import detect_contacts
from ndo_pin.sim import MultiSineReference
from ndo_pin.sim.surface_pushes import (
    FR3_FINGERS,
    fr3_mujoco,
    random_pushes,
    record_pushes,
    urdf_mujoco,
)

LINKS = (*(f"fr3_link{i}" for i in range(1, 8)), "fr3_hand")
PANDA_LINKS = (*(f"panda_link{i}" for i in range(1, 8)), "panda_hand")
POSES = (
    (0.0, -0.5, 0.0, -2.2, 0.0, 1.8, 0.8),
    (0.6, 0.2, -0.4, -1.6, 0.4, 2.2, -0.5),
    (-0.8, -0.2, 0.5, -2.5, -0.3, 1.3, 0.3),
)
QUIET = (0.05, 0.45)  # [s]: the first push starts at 0.5 s
# [s] between a push's end and the next one's start: the held arm takes about half a second
# to settle after a push, and 0.25 s merged three pushes on link 3 into one event (one pose,
# seed 5), which then stood for all three
GAP = 0.6
# [rad/s] the recorded q̇'s noise: the quiet σ of the residual (0.05/0.10/0.07/0.06 N·m on
# joints 1-4) is then 0.7-1.4 times that of the vendored real Panda trials
# (0.07-0.08/0.07-0.09/0.05-0.07/0.04-0.05, tests/data/panda_touches); the library's 2e-3
# gave 0.11/0.19/0.14/0.12, two to three times the real arm's, on the joints links 3-4 need
DQ_NOISE = 1e-3
# [1/s] the momentum observer's gain: its residual's noise grows as √K, and a push held
# 0.3 s needs no faster residual than 1/K = 50 ms; at the library's K = 45 links 3 and 4
# are named less often (docs/contact.md gives both)
GAIN = 20.0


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


def _identified(nominal, plant, q0):
    """``ndo_pin.identify`` on 20 s of the plant tracking a multisine about q0."""
    rng = np.random.default_rng(0)
    amplitude = np.full((7, 3), 0.15)
    amplitude[:, 1:] = 0.07
    frequency = np.array([[0.11, 0.23, 0.37]]) * rng.uniform(0.8, 1.25, (7, 1))
    phase = rng.uniform(0.0, 2 * np.pi, (7, 3))
    reference = MultiSineReference(
        tuple(q0), tuple(map(tuple, amplitude)), tuple(map(tuple, frequency)),
        tuple(map(tuple, phase)),
    )  # fmt: skip
    free = record_pushes(nominal, plant, reference.sample(0.0)[0], (), reference=reference,
                         duration=20.0, dq_noise=DQ_NOISE)  # fmt: skip
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # some parameters are not excited: kept near the URDF
        return ndo_pin.identify(nominal, _log(nominal, free), friction=None, armature=False)


@lru_cache(maxsize=2)
def arm(robot: str = "fr3"):
    """(nominal model, MuJoCo plant, identified model, its IdentificationReport) of "fr3"
    (franky-sim's) or "panda" (example-robot-data's URDF in MuJoCo, ``urdf_mujoco``)."""
    if robot == "fr3":
        nominal = ndo_pin.load_model(str(franky_sim_fr3()), lock_joints=FR3_FINGERS)
        plant = fr3_mujoco(perturb=0.1, seed=1)
    else:
        nominal = ndo_pin.load_model("panda_arm")
        plant = urdf_mujoco("panda_arm", perturb=0.1, seed=1)
    found = _identified(nominal, plant, POSES[0])
    return nominal, plant, found.model, found.report


@lru_cache(maxsize=8)
def _world_mesh(robot: str, q0: tuple):
    """Every collision mesh of the robot posed at q0 (world), for ``reachable``."""
    from ndo_pin.contact.source import urdf_source

    nominal = arm(robot)[0]
    source = urdf_source(nominal, urdf=franky_sim_fr3()) if robot == "fr3" else urdf_source(
        "panda_arm")  # fmt: skip
    return posed_mesh(nominal, q0, source)


def _reachable(robot: str, q0, push) -> bool:
    """Whether a pusher can make ``push`` on the arm held at q0 (``_reach.reachable``)."""
    import pinocchio as pin

    nominal = arm(robot)[0]
    data = nominal.createData()
    pin.forwardKinematics(nominal, data, np.asarray(q0, float))
    placement = data.oMi[push.joint]
    return reachable(_world_mesh(robot, tuple(q0)), placement.act(push.point),
                     placement.rotation @ push.force)  # fmt: skip


def reachable_pushes(truth, links, per_link, rng, robot: str, q0) -> list:
    """``random_pushes`` of ``per_link`` on each link, each one drawn again (up to 20
    times) until a pusher can make it (``_reach.reachable``: a push whose pusher would
    stand inside the arm, at a joint say, is no truth), timed one after the other."""
    from ndo_pin.sim.surface_pushes import SurfacePush

    kept = []
    for link in links:
        for _ in range(per_link):
            for _attempt in range(20):
                (push,) = random_pushes(truth, [link], 1, rng)
                if _reachable(robot, q0, push):
                    break
            kept.append(push)
    pushes, t = [], 0.5
    for push in kept:  # from 0.5 s, GAP apart
        pushes.append(SurfacePush(push.link, push.joint, push.point, push.force, t))
        t = pushes[-1].end + GAP
    return pushes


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


def run(per_link: int, seed: int = 5, model: str = "identified", poses=POSES, robot="fr3",
        links=None, gain: float = GAIN):  # fmt: skip
    """[(Scored, EventLocalization or None, (t, q, residual, sigma) of the event)] for
    ``per_link`` pushes per link (``links``: the robot's ``LINKS`` if None) at every pose,
    the residual from a momentum observer of gain ``gain`` [1/s]."""
    nominal, plant, identified, _ = arm(robot)
    links = (LINKS if robot == "fr3" else PANDA_LINKS) if links is None else links
    used = identified if model == "identified" else nominal
    truth = contact_surfaces(nominal, spacing=0.0043)
    surfaces = contact_surfaces(nominal)
    rng = np.random.default_rng(seed)
    out = []
    for number, q0 in enumerate(poses):
        pushes = reachable_pushes(truth, links, per_link, rng, robot, q0)
        recording = record_pushes(nominal, plant, q0, pushes, seed=number, dq_noise=DQ_NOISE)
        log = _log(nominal, recording)
        estimate = ndo_pin.estimate(ndo_pin.MomentumObserver(used, gain), log)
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


def table(rows: list[Scored], links=LINKS) -> dict[str, dict[str, float]]:
    """Per link (and "3-hand"): n, found, right (link), named (first consistent link),
    point median / p90 [m], magnitude and direction medians, in_set, spread median."""
    out = {}
    groups = {link: [r for r in rows if r.link == link] for link in links}
    groups["3-hand"] = [r for r in rows if r.link not in (*LINKS[:2], *PANDA_LINKS[:2])]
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


PAIRS = (
    ("fr3_link5", "fr3_hand"), ("fr3_link4", "fr3_link7"), ("fr3_link6", "fr3_hand"),
    ("fr3_link3", "fr3_link6"), ("fr3_link5", "fr3_link7"), ("fr3_link4", "fr3_hand"),
)  # fmt: skip


def two_at_once(pairs=PAIRS, seed: int = 3):
    """[(EventLocalization, world points (2, 3) [m] of the pushes (proximal first))]: two
    pushes on the links of each pair, starting together, at the poses in turn."""
    from ndo_pin.sim.surface_pushes import SurfacePush

    nominal, plant, identified, _ = arm()
    truth = contact_surfaces(nominal, spacing=0.0043)
    surfaces = contact_surfaces(nominal)
    rng = np.random.default_rng(seed)
    out = []
    for number, (a, b) in enumerate(pairs):
        first = random_pushes(truth, [a], 1, rng)[0]
        other = random_pushes(truth, [b], 1, rng)[0]
        other = SurfacePush(other.link, other.joint, other.point, other.force, first.start)
        q0 = POSES[number % len(POSES)]
        recording = record_pushes(
            nominal, plant, q0, [first, other], seed=number, dq_noise=DQ_NOISE
        )
        log = _log(nominal, recording)
        estimate = ndo_pin.estimate(ndo_pin.MomentumObserver(identified, GAIN), log)
        quiet = (estimate.t >= QUIET[0]) & (estimate.t <= QUIET[1])
        event = max(detect_contacts(estimate, quiet=QUIET), key=lambda e: e.end - e.start)
        rows = (estimate.t >= event.start) & (estimate.t <= event.end)
        t = estimate.t[rows]
        found = localize_event(
            identified, log.q[np.searchsorted(log.t, t)], estimate.f_hat[rows] - event.tare,
            sigma=residual_sigma(estimate.f_hat[quiet]), surfaces=surfaces, t=t,
        )  # fmt: skip
        out.append((found, recording.point))
    return out
