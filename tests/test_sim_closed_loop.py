"""Closed-loop runs: controller sign, the observer protocol, the paper's two cases.

The two full cases (10 s each, with and without NDO) run once per module, ≈ 2.5 s.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from ndo_pin.errors import GainError, InvalidInputError
from ndo_pin.reproduction import run_case
from ndo_pin.sim.controller import ComputedTorqueController
from ndo_pin.sim.scenarios import FRICTION_PAYLOAD, RIPPLE
from ndo_pin.sim.simulate import nominal_model, simulate


class ZeroObserver:
    """A do-nothing observer following the DisturbanceObserver protocol."""

    def __init__(self, model, gain=None):
        self._model = model

    @property
    def model(self):
        return self._model

    @property
    def estimate(self):
        return np.zeros(self._model.nv)

    def update(self, q, dq, tau, dt):
        return np.zeros(self._model.nv)

    def reset(self, q=None, dq=None, estimate=None):
        pass


@pytest.fixture(scope="module")
def cases():
    return {scenario.name: run_case(scenario) for scenario in (RIPPLE, FRICTION_PAYLOAD)}


def test_exact_model_tracks_up_to_the_zero_order_hold_lag():
    # No unknowns: the only error left is the torque held for dt while G(q), C q̇ and q̈_d
    # move on, a half-sample lag (≈ dt/2 · dτ/dt), so the error is small and ∝ dt.
    exact = dataclasses.replace(RIPPLE, name="exact", ripples=())
    errors = []
    for dt in (1e-3, 5e-4):
        result = simulate(dataclasses.replace(exact, dt=dt), compensate=False, duration=3.0)
        np.testing.assert_allclose(result.f_dis, 0.0, atol=1e-9)
        errors.append(np.abs(result.tracking_error).max())
    assert errors[0] < 3e-4  # measured 1.5e-4 rad, vs 3e-2 to 3e-1 rad under disturbances
    assert 1.7 < errors[0] / errors[1] < 2.3  # first order in dt


def test_controller_subtracts_the_estimate():
    model = nominal_model("arm3r")
    controller = ComputedTorqueController(model, kp=25.0, kd=10.0)
    q, dq = np.array([0.1, 0.5, -1.0]), np.array([0.2, -0.1, 0.3])
    args = (q, dq, q + 0.01, dq, np.zeros(3))
    f_hat = np.array([1.0, -2.0, 3.0])
    np.testing.assert_allclose(
        controller.torque(*args, f_hat), controller.torque(*args) - f_hat, atol=1e-12
    )
    with pytest.raises(GainError, match="positive finite kp"):
        ComputedTorqueController(model, kp=-1.0, kd=10.0)


def test_any_protocol_observer_runs_and_zero_estimate_means_no_compensation():
    short = dataclasses.replace(RIPPLE, transient=0.0)
    zero = simulate(short, compensate=True, observer=ZeroObserver, duration=1.0)
    plain = simulate(short, compensate=False, duration=1.0)
    assert zero.observer == "ZeroObserver"
    np.testing.assert_allclose(zero.q, plain.q, atol=1e-14)
    with pytest.raises(InvalidInputError, match="expected an observer with model"):
        simulate(short, observer=object(), duration=0.1)


@pytest.mark.parametrize("name", ["ripple", "friction_payload"])
def test_ndo_improves_tracking_at_least_tenfold_per_joint(cases, name):
    # Issue target 5×; measured 13.6–25.7× (ripple) and 14.9–24.3× (friction + payload).
    improvement = np.array(cases[name].improvement)
    assert improvement.min() > 10.0, improvement


@pytest.mark.parametrize("name", ["ripple", "friction_payload"])
def test_results_have_documented_shapes(cases, name):
    result = cases[name].with_ndo
    count = len(result.time)
    assert count == 10001
    for field in ("q", "dq", "q_desired", "dq_desired", "tau", "f_dis", "f_hat"):
        assert getattr(result, field).shape == (count, 3)
    assert result.tip.shape == result.tip_desired.shape == (count, 3)
    assert not result.q.flags.writeable


def test_estimation_converges_in_case_two(cases):
    result = cases["friction_payload"].with_ndo
    metrics = cases["friction_payload"].metrics_with
    error = np.linalg.norm(result.estimation_error, axis=1)
    last_second = result.time >= result.time[-1] - 1.0
    # The estimate starts at 0 against a ≈ 20 N·m payload + friction load and locks on:
    # the last second's RMS error is below 5 % of the initial error (measured ≈ 1.5 %) ...
    assert np.sqrt(np.mean(error[last_second] ** 2)) < 0.05 * error[0]
    # ... and after the 1 s transient every joint's RMS error is under 12 % of its
    # disturbance RMS (measured 8 %, 4 %, 1.5 %: joint 1's Coulomb reversals lag the most).
    ratio = np.array(metrics.estimation_rmse) / np.array(metrics.disturbance_rms)
    assert ratio.max() < 0.12, ratio


def test_halving_the_plant_substep_leaves_the_metrics_unchanged():
    coarse = dataclasses.replace(FRICTION_PAYLOAD, substeps=1)
    fine = dataclasses.replace(FRICTION_PAYLOAD, substeps=2)
    a, b = (simulate(s, compensate=True, duration=2.0) for s in (coarse, fine))
    # The tracking error is ~1e-2 rad; the integration changes it by < 1e-7 rad.
    np.testing.assert_allclose(a.q, b.q, atol=1e-7)
    np.testing.assert_allclose(a.f_dis, b.f_dis, atol=1e-4)


def test_readme_case_table_is_what_these_runs_give(cases):
    # The README's reproduce block, case rows: the 10 s runs of this module's fixture.
    from pathlib import Path

    from ndo_pin.reproduction.report import format_table

    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text().splitlines()
    lines = format_table(cases, []).splitlines()[:7]  # the header and 3 rows per case
    assert lines[-1].strip().startswith("improvement")
    for line in lines:
        assert line in readme, line
