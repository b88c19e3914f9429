"""Run one sample of a study through the engine and measure it: one row per observer.

Per sample, 1 + n runs on the same true robot: one run without compensation in which every
observer reads the same samples (the estimation measures, a like-for-like comparison), and
one run compensated by each observer in turn (its tracking). Measured after the base
scenario's transient:

=========================  ================================================================
column                     meaning
=========================  ================================================================
sample, observer           the sample's index and the observer's label
status                     ``"ok"``, or ``"diverged"`` when the compensated run left the
                           finite numbers (its tracking columns are NaN then)
tracking_rmse_without      ‖RMS(q_d − q)‖ over joints without compensation [rad]
tracking_rmse_with         the same compensated by this observer [rad]
improvement                without / with [–]; ``kept`` is improvement ≥ the spec's target
estimation_rmse            ‖RMS(f_dis − f̂)‖ over joints, uncompensated run [N·m]
estimation_relative        estimation_rmse / ‖RMS(f_dis)‖ [–]
settling_s                 lock-on time from f̂ = 0: the first t at which the 50 ms mean of
                           f_dis − f̂ has a norm under 20 % of ‖RMS(f_dis)‖ [s] (the mean
                           keeps white noise out; NaN if it never does)
estimate_noise             ‖σ(Δ(f̂ − f_dis))‖/√2: the white part of the error [N·m]
drawn parameters           ``sampling.Draw.parameters`` (model_error, payload_kg, ...)
=========================  ================================================================
"""

from __future__ import annotations

import math

import numpy as np
from scipy.ndimage import uniform_filter1d

from ndo_pin.errors import NdoError
from ndo_pin.sim.metrics import run_metrics
from ndo_pin.sim.results import SimulationResult
from ndo_pin.sim.simulate import scenario_model, simulate
from ndo_pin.study.sampling import draw
from ndo_pin.study.spec import StudySpec

__all__ = ["SETTLING_FRACTION", "SETTLING_WINDOW", "run_chunk", "run_sample"]

SETTLING_FRACTION = 0.2  # of ‖RMS(f_dis)‖, the settling band
SETTLING_WINDOW = 0.05  # [s], the moving mean before the band test


def _norm_rms(x: np.ndarray) -> float:
    return float(np.linalg.norm(np.sqrt(np.mean(np.square(x), axis=0))))


def _estimation(result: SimulationResult, label: str, transient: float) -> dict[str, float]:
    window = result.time >= transient - 1e-12
    error = result.f_dis - result.estimates[label]
    scale = _norm_rms(result.f_dis[window])
    width = max(1, round(SETTLING_WINDOW / result.dt))
    mean = uniform_filter1d(error, width, axis=0, origin=(width - 1) // 2)  # trailing mean
    inside = np.flatnonzero(np.linalg.norm(mean, axis=1) <= SETTLING_FRACTION * scale)
    settling = float(result.time[inside[0]]) if inside.size else math.nan
    rmse = _norm_rms(error[window])
    return {
        "estimation_rmse": rmse,
        "estimation_relative": rmse / scale if scale > 0.0 else math.nan,
        "settling_s": settling,
        "estimate_noise": float(np.linalg.norm(np.std(np.diff(error[window], axis=0), axis=0)))
        / math.sqrt(2.0),
    }


def _tracking(result: SimulationResult, transient: float) -> float:
    return run_metrics(result, transient).tracking_rmse_norm


def run_sample(spec: StudySpec, index: int) -> list[dict]:
    """The rows of sample ``index`` (one per observer, in the spec's order)."""
    nominal = scenario_model(spec.base)
    sample = draw(spec, index, nominal)
    scenario, transient = sample.scenario, spec.base.transient
    observers = {o.label: o.build(nominal, sample.gain_scale) for o in spec.observers}
    watched = simulate(scenario, compensate=False, model=nominal, observers=observers)
    without = _tracking(watched, transient)
    rows = []
    for choice in spec.observers:
        try:
            compensated = simulate(
                scenario, True, observer=choice.build(nominal, sample.gain_scale), model=nominal
            )
            status, with_ = "ok", _tracking(compensated, transient)
        except NdoError:
            status, with_ = "diverged", math.nan
        improvement = without / with_ if with_ > 0.0 else math.nan
        rows.append(
            {
                "sample": index,
                "observer": choice.label,
                "status": status,
                "tracking_rmse_without": without,
                "tracking_rmse_with": with_,
                "improvement": improvement,
                "kept": bool(improvement >= spec.improvement_target),
                **_estimation(watched, choice.label, transient),
                **sample.parameters,
            }
        )
    return rows


def run_chunk(spec: StudySpec, indices: tuple[int, ...]) -> list[dict]:
    """The rows of several samples (one task of the scheduler), in index order."""
    return [row for index in indices for row in run_sample(spec, index)]
