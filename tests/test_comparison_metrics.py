"""Comparison metrics on synthetic runs with known answers, and the cost timer."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest

from ndo_pin.bench import bench_model
from ndo_pin.comparison import metrics
from ndo_pin.comparison.scenarios import EstimationRun
from ndo_pin.errors import InvalidInputError
from ndo_pin.models.loading import load_model
from ndo_pin.observers.nonlinear import NonlinearDisturbanceObserver

DT = 1e-3


def _run(f_dis, estimate, event=0.0) -> EstimationRun:
    time_ = np.arange(len(f_dis)) * DT
    q = np.zeros((len(f_dis), 1))
    return EstimationRun("synthetic", DT, time_, q, f_dis, {"obs": estimate}, event)


def _step_run(tau: float | None):
    """f_dis jumps from 0 to (3, 4) (norm 5) at t = 0.1 s; f̂ follows with time constant tau."""
    t = np.arange(801) * DT
    on = (t >= 0.1 - 1e-12)[:, None]
    f_dis = on * np.array([3.0, 4.0])
    if tau is None:
        return _run(f_dis, np.zeros_like(f_dis), 0.1)
    lag = 1.0 - np.exp(-np.clip(t - 0.1, 0.0, None) / tau)[:, None]
    return _run(f_dis, f_dis * lag, 0.1)


def test_rms_error_of_a_constant_and_a_sine():
    t = np.arange(1000) * DT  # one full period of a 1 Hz sine
    error = np.stack([np.full_like(t, 2.0), np.sin(2 * np.pi * t)], axis=1)
    run = _run(np.zeros_like(error), error)
    np.testing.assert_allclose(metrics.rms_error(run, "obs"), [2.0, np.sqrt(0.5)], rtol=1e-12)
    np.testing.assert_allclose(metrics.rms_error(run, "obs", 0.5, 0.6)[0], 2.0, rtol=1e-12)
    with pytest.raises(InvalidInputError, match=r"expected samples in \[5.0, 6.0\] s, got none"):
        metrics.rms_error(run, "obs", 5.0, 6.0)


def test_settling_time_of_a_first_order_lag_is_tau_ln20():
    tau = 0.02
    # ‖e‖ = 5 exp(-t/τ) falls below 5 % of the jump at τ ln 20 = 0.0599 s: the sample at 0.060.
    assert math.ceil(tau * math.log(20.0) / DT) * DT == pytest.approx(0.060)
    np.testing.assert_allclose(metrics.settling_time(_step_run(tau), "obs"), 0.060, atol=1e-9)
    np.testing.assert_allclose(
        metrics.settling_time(_step_run(tau), "obs", fraction=0.01), 0.093, atol=1e-9
    )  # τ ln 100 = 0.0921 s


def test_settling_time_zero_inf_and_errors():
    exact = _step_run(None)
    exact = _run(exact.f_dis, exact.f_dis.copy(), 0.1)
    assert metrics.settling_time(exact, "obs") == 0.0  # never above the threshold
    one_late = _step_run(1e-9)  # the event sample still holds the old estimate
    np.testing.assert_allclose(metrics.settling_time(one_late, "obs"), DT, atol=1e-12)
    assert metrics.settling_time(_step_run(None), "obs") == math.inf  # never follows
    flat = _run(np.ones((100, 2)), np.ones((100, 2)), 0.05)
    with pytest.raises(InvalidInputError, match=r"expected a step of f_dis at t = 0.05 s"):
        metrics.settling_time(flat, "obs")
    with pytest.raises(InvalidInputError, match=r"expected a fraction in \(0, 1\), got 1.5"):
        metrics.settling_time(_step_run(0.02), "obs", fraction=1.5)


def test_noise_amplification_recovers_the_added_sigma_despite_a_transient():
    clean = _step_run(0.2)  # slow: still far from settled at the end
    rng = np.random.default_rng(3)
    noise = rng.normal(0.0, [0.1, 0.3], clean.f_dis.shape)
    noisy = _run(clean.f_dis, clean.estimates["obs"] + noise, 0.1)
    sigma = metrics.noise_amplification(noisy, clean, "obs", start=0.3)
    np.testing.assert_allclose(sigma, [0.1, 0.3], rtol=0.08)  # 501 samples: ±3 % (1σ)
    short = _run(clean.f_dis[:10], clean.estimates["obs"][:10])
    with pytest.raises(InvalidInputError, match=r"expected runs of equal length, got 10 and 801"):
        metrics.noise_amplification(short, clean, "obs", 0.0)


def test_noise_at_settling_interpolates_a_power_law_exactly():
    # noise = 2 / settling: linear in log–log, so the interpolation is exact.
    rows = [(g, 1.0 / g, 2.0 * g) for g in (10.0, 20.0, 40.0, 80.0)] + [(5.0, math.inf, 1.0)]
    np.testing.assert_allclose(metrics.noise_at_settling(rows, 0.03), 2.0 / 0.03, rtol=1e-12)
    np.testing.assert_allclose(metrics.noise_at_settling(rows, 0.1), 20.0, rtol=1e-12)
    assert math.isnan(metrics.noise_at_settling(rows, 0.2))  # slower than the slowest gain
    assert math.isnan(metrics.noise_at_settling(rows, 0.005))
    assert math.isnan(metrics.noise_at_settling([], 0.1))


class _BusyObserver:
    """Spends a known time per update, and counts the calls."""

    def __init__(self, model, seconds=50e-6):
        self.model, self.seconds, self.calls = model, seconds, 0

    def reset(self, q=None, dq=None, estimate=None):
        self.primed = q is not None

    def update(self, q, dq, tau, dt):
        self.calls += 1
        end = time.perf_counter() + self.seconds
        while time.perf_counter() < end:
            pass
        return dq


def test_update_costs_time_update_alone_best_of_batches():
    model = load_model("arm3r")
    made = []

    def make(m):
        made.append(_BusyObserver(m))
        return made[-1]

    cost = metrics.update_costs({"busy": make}, model, number=50, repeat=4)["busy"]
    assert made[0].primed  # primed before timing
    assert made[0].calls == 50 * (1 + 4)  # one warm-up batch, then the timed ones
    assert 50.0 <= cost <= 80.0  # 50 µs of work; the harness adds little (measured < 2 µs)
    with pytest.raises(InvalidInputError, match=r"expected number, repeat >= 1, got 0, 3"):
        metrics.update_costs({"busy": make}, model, number=0, repeat=3)


def test_cost_per_update_agrees_with_bench():
    model = load_model("arm3r")
    ndo = metrics.cost_per_update(lambda m: NonlinearDisturbanceObserver(m, 50.0), model)
    aba = metrics.aba_cost(model)
    row = bench_model("arm3r", number=1000, repeat=7)
    # Same sample, same method: equal up to the machine's noise (within ±20 % on an idle
    # machine; 2.2× once with the other core running the suite: timed moments apart)
    assert 1 / 3 <= ndo / row.default_us <= 3.0
    assert ndo > 2.0 * aba  # one RNEA + one CRBA + one LU solve against one ABA
