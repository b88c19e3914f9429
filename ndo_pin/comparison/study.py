"""The observer comparison: every number of notebook 03 and of ``reproduce``'s comparison figure.

Observers (labels of :func:`observers_for`), each at one published or protocol gain:

* ``NDO c·X``: the paper's observer, Y = c·X, c = 50 on the 3R arm (the paper's value) and
  c = 100 on the Panda (the smallest round value that passes KDL's protocol there);
* ``momentum K=45``: generalised-momentum observer at KDL's gain;
* ``DOB Q¹ ω=45``, ``DOB Q² ω=45``: classical DOB on the rigid-body nominal model with a
  first- or second-order Q filter at the same bandwidth;
* ``DOB decoupled``: the textbook linear DOB (constant diagonal inertia), paper cases only;
* ``NDO c=250``: the NDO as fast as ``momentum K=45`` on the 3R arm's step, paper cases only;
* ``SMO ω=45``, ``Kalman r=10``, ``FDO ω=45``: the sliding-mode, Kalman and filtered-dynamics
  observers of the momentum balance at their defaults (``observers.registry``).

Measures: RMS estimation error on the paper's two cases (10 s, after the 1 s transient);
5 % settling time after a step wrench at the tip, on the 3R arm and the Panda; the σ that
white velocity noise (σ = 0.01 rad/s on every joint) adds to f̂ on the same run, from
t = 0.3 s on (``metrics.noise_amplification``); the cost of one update, timed as
``ndo_pin.bench`` does, next to one ABA call on the same model; and a gain sweep per family
(settling time against noise), from which ``findings`` compares families at equal settling
time.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from functools import partial

import numpy as np

from ndo_pin.comparison import metrics, scenarios
from ndo_pin.comparison.arms import Arm, arm3r, panda_arm
from ndo_pin.errors import InvalidInputError
from ndo_pin.observers.base import ObserverFactory
from ndo_pin.observers.linear_dob import LinearDisturbanceObserver
from ndo_pin.observers.momentum import MomentumObserver
from ndo_pin.observers.nonlinear import NonlinearDisturbanceObserver
from ndo_pin.observers.registry import family_observer

__all__ = [
    "FAMILY_LABELS",
    "NDO_GAIN",
    "NDO_MATCHED_GAIN",
    "STEP_WRENCHES",
    "SWEEPS",
    "ComparisonResult",
    "observers_for",
    "run_comparison",
    "table",
]

NDO_GAIN = {"arm3r": 50.0, "panda (7 DOF)": 100.0}  # c of Y = c·X [N·m·s/rad]
# c at which the NDO's 5 % step settling on the 3R arm matches the momentum observer's at
# K = 45 (measured: 0.065 s against 0.066 s), for a like-for-like look at the paper's cases.
NDO_MATCHED_GAIN = 250.0
STEP_WRENCHES = {  # [N, N·m], world-aligned at the tip
    "arm3r": (0.0, 10.0, -20.0, 0.0, 0.0, 0.0),
    "panda (7 DOF)": (10.0, -5.0, -15.0, 0.5, -0.3, 0.2),
}
FAMILY_LABELS = {"smo": "SMO ω=45", "kalman": "Kalman r=10", "fdo": "FDO ω=45"}
"""registry kind -> label of the momentum-balance observers, each at its default gain."""
VELOCITY_NOISE = 0.01  # [rad/s]
NOISE_FROM = 0.3  # [s]: noise is on from t = 0; by 0.3 s even K = 5 s⁻¹ reaches 95 % variance
SWEEPS = {  # family -> gains; c [N·m·s/rad] for the NDO, K or ω [1/s] for the others
    "NDO c·X": (10.0, 25.0, 50.0, 100.0, 200.0, 400.0),
    "momentum": (5.0, 10.0, 20.0, 45.0, 90.0, 180.0),
    "DOB Q²": (10.0, 20.0, 45.0, 90.0, 180.0, 360.0),
}


def _family(name: str, gain: float) -> ObserverFactory:
    if name == "NDO c·X":
        return lambda model: NonlinearDisturbanceObserver(model, gain)
    if name == "momentum":
        return lambda model: MomentumObserver(model, gain)
    return lambda model: LinearDisturbanceObserver(model, gain, order=2)


def observers_for(
    arm_name: str, decoupled: bool = False, matched: bool = False
) -> dict[str, ObserverFactory]:
    """Label -> factory of the compared observers on one arm (a key of ``NDO_GAIN``).

    Args:
        arm_name: the arm, for the NDO's gain.
        decoupled: add ``DOB decoupled``.
        matched: add the speed-matched ``NDO c=250`` (``NDO_MATCHED_GAIN``).
    """
    chosen = {
        "NDO c·X": _family("NDO c·X", NDO_GAIN[arm_name]),
        "momentum K=45": _family("momentum", 45.0),
        "DOB Q¹ ω=45": lambda model: LinearDisturbanceObserver(model, 45.0, order=1),
        "DOB Q² ω=45": _family("DOB Q²", 45.0),
    }
    for kind, label in FAMILY_LABELS.items():
        chosen[label] = partial(family_observer, kind)
    if matched:
        chosen[f"NDO c={NDO_MATCHED_GAIN:g}"] = _family("NDO c·X", NDO_MATCHED_GAIN)
    if decoupled:
        chosen["DOB decoupled"] = lambda model: LinearDisturbanceObserver(
            model, 45.0, order=2, nominal="decoupled"
        )
    return chosen


@dataclass(frozen=True)
class ComparisonResult:
    """All measured numbers. Mappings are keyed case/arm name -> observer label.

    Attributes:
        paper_rms: RMS of f̂ − f_dis per joint on each paper case [N·m], (3,) arrays.
        paper_disturbance_rms: RMS of f_dis per joint on each case [N·m], (3,).
        settling: 5 % settling time after the step wrench [s].
        noise: max over joints of σ(f̂ − f_dis) with velocity noise [N·m].
        cost: wall time of one update [µs], best of interleaved batches (``metrics``).
        aba_cost: arm -> wall time of one Pinocchio ABA call on the same sample [µs].
        sweep: arm -> family -> rows (gain, settling time [s], noise [N·m]).
        step_runs: arm -> the noise-free step run (for plots).
    """

    paper_rms: Mapping[str, Mapping[str, np.ndarray]]
    paper_disturbance_rms: Mapping[str, np.ndarray]
    settling: Mapping[str, Mapping[str, float]]
    noise: Mapping[str, Mapping[str, float]]
    cost: Mapping[str, Mapping[str, float]]
    aba_cost: Mapping[str, float]
    sweep: Mapping[str, Mapping[str, tuple[tuple[float, float, float], ...]]]
    step_runs: Mapping[str, scenarios.EstimationRun]


def _step_measures(
    arm: Arm, chosen: Mapping[str, ObserverFactory], t_step: float, duration: float
) -> tuple[scenarios.EstimationRun, dict[str, float], dict[str, float]]:
    wrench = np.array(STEP_WRENCHES[arm.name])
    clean = scenarios.step_wrench(arm, wrench, chosen, t_step, duration)
    noisy = scenarios.step_wrench(arm, wrench, chosen, t_step, duration, VELOCITY_NOISE, seed=1)
    settling = {label: metrics.settling_time(clean, label) for label in chosen}
    noise = {
        label: float(metrics.noise_amplification(noisy, clean, label, NOISE_FROM).max())
        for label in chosen
    }
    return clean, settling, noise


def run_comparison(
    paper_duration: float = 10.0,
    step_duration: float = 0.8,
    cost_number: int = 1000,
    cost_repeat: int = 7,
    sweep: bool = True,
    paper_runs: Mapping[str, scenarios.EstimationRun] | None = None,
) -> ComparisonResult:
    """Run every scenario (about 10 s of computing at the defaults on one core).

    Args:
        paper_duration: simulated time of each paper case [s], > 1 (the transient).
        step_duration: simulated time of the step scenarios [s], step at 0.1 s; > 0.4 so
            that the noise window (from 0.3 s) holds samples, ≥ 0.8 for the slowest gains
            of the sweep to settle.
        cost_number: updates per timed batch.
        cost_repeat: timed batches per observer; the best counts.
        sweep: also run the gain sweeps.
        paper_runs: case -> a run of that paper case that already carries every observer of
            ``observers_for("arm3r", decoupled=True, matched=True)`` (uncompensated, e.g.
            ``reproduce``'s run without NDO); those cases are not run again and
            ``paper_duration`` does not apply to them.

    Raises:
        InvalidInputError: a duration too short for its measures, or a given paper run
            that lacks an observer.
    """
    if not (paper_duration > 1.0 and step_duration > 0.4):
        raise InvalidInputError(
            f"expected paper_duration > 1 s and step_duration > 0.4 s, got {paper_duration!r},"
            f" {step_duration!r}"
        )
    three, seven = arm3r(), panda_arm()
    paper_rms, paper_f = {}, {}
    for case in ("ripple", "friction_payload"):
        chosen = observers_for(three.name, decoupled=True, matched=True)
        if paper_runs is not None and case in paper_runs:
            run = paper_runs[case]
            missing = [label for label in chosen if label not in run.estimates]
            if missing:
                raise InvalidInputError(
                    f"expected the {case} run to carry every compared observer, missing {missing}"
                )
        else:
            run = scenarios.paper_case(case, three.model, chosen, paper_duration)
        paper_rms[case] = {label: metrics.rms_error(run, label, 1.0) for label in chosen}
        paper_f[case] = np.sqrt(np.mean(run.f_dis[run.time >= 1.0] ** 2, axis=0))
    settling, noise, cost, aba, sweeps, runs = {}, {}, {}, {}, {}, {}
    for arm in (three, seven):
        chosen = observers_for(arm.name)
        runs[arm.name], settling[arm.name], noise[arm.name] = _step_measures(
            arm, chosen, 0.1, step_duration
        )
        cost[arm.name] = metrics.update_costs(chosen, arm.model, cost_number, cost_repeat)
        aba[arm.name] = metrics.aba_cost(arm.model, cost_number, cost_repeat)
        if sweep:
            grid = {
                (family, gain): _family(family, gain)
                for family, gains in SWEEPS.items()
                for gain in gains
            }
            labelled = {f"{family} {gain:g}": make for (family, gain), make in grid.items()}
            _, times, noises = _step_measures(arm, labelled, 0.1, step_duration)
            sweeps[arm.name] = {
                family: tuple(
                    (gain, times[f"{family} {gain:g}"], noises[f"{family} {gain:g}"])
                    for gain in gains
                )
                for family, gains in SWEEPS.items()
            }
    return ComparisonResult(paper_rms, paper_f, settling, noise, cost, aba, sweeps, runs)


def table(result: ComparisonResult) -> str:
    """A plain-text summary of the result (one row per observer)."""
    lines = []
    for case, rows in result.paper_rms.items():
        lines.append(
            f"paper case {case}: RMS of f_dis per joint"
            f" {np.round(result.paper_disturbance_rms[case], 2).tolist()} N·m"
        )
        for label, rms in rows.items():
            lines.append(f"  {label:16s} RMS error {np.round(rms, 3).tolist()} N·m")
    for arm in result.settling:
        lines.append(
            f"step wrench, {arm}: settling 5 % [s] | noise σ [N·m] | cost [µs] (× one ABA"
            f" = {result.aba_cost[arm]:.2f} µs)"
        )
        for label in result.settling[arm]:
            cost = result.cost[arm][label]
            ratio = cost / result.aba_cost[arm]
            lines.append(
                f"  {label:16s} {result.settling[arm][label]:8.3f} | "
                f"{result.noise[arm][label]:7.3f} | {cost:6.2f} ({ratio:.1f}×)"
            )
    return "\n".join(lines)
