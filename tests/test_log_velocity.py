"""Velocity from positions: Savitzky–Golay, exact on polynomials, zero delay, stated noise gain."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.signal import savgol_filter

from ndo_pin.errors import LogError
from ndo_pin.logs import JointLog
from ndo_pin.logs.velocity import noise_gain, velocity_from_positions


def _jittered(n=400, seed=0):
    return np.cumsum(np.random.default_rng(seed).uniform(0.5e-3, 1.5e-3, n))


def test_quadratics_are_differentiated_exactly_on_a_jittered_grid():
    t = _jittered()
    q = np.column_stack([3.0 * t**2 - t + 0.5, -2.0 * (t - 0.1) ** 2])
    dq = velocity_from_positions(t, q, window=9, order=2)
    expected = np.column_stack([6.0 * t - 1.0, -4.0 * (t - 0.1)])
    np.testing.assert_allclose(dq, expected, rtol=0, atol=1e-9)


def test_uniform_grid_is_scipy_savgol_and_the_general_fit_agrees():
    t = np.arange(300) * 1e-3
    q = np.sin(2 * np.pi * 2.0 * t)[:, None] * [1.0, 0.5]
    dq = velocity_from_positions(t, q)
    expected = savgol_filter(q, 11, 2, deriv=1, delta=1e-3, axis=0, mode="interp")
    np.testing.assert_allclose(dq, expected, rtol=0, atol=1e-12)  # delta = median dt
    nudged = t.copy()
    nudged[1::2] += 1e-12  # no longer "uniform": the general least-squares path
    np.testing.assert_allclose(velocity_from_positions(nudged, q), dq, rtol=0, atol=1e-6)


def test_zero_delay_on_a_sine():
    # A lag δ would show as an error ≈ ω²·A·δ in phase with −sin; the centred fit has none:
    # the error is the filter's small amplitude loss, in phase with cos.
    t = np.arange(2000) * 1e-3
    omega = 2 * np.pi * 1.5
    dq = velocity_from_positions(t, np.sin(omega * t)[:, None])[:, 0]
    inner = slice(10, -10)
    error = dq[inner] - omega * np.cos(omega * t[inner])
    lag_component = error @ -np.sin(omega * t[inner]) / (error.size / 2) / omega**2
    assert abs(lag_component) < 1e-6  # s, a thousandth of a sample (one sample of lag: 1e-3)
    assert np.abs(error).max() < 1e-3 * omega


def test_noise_gain_is_as_stated():
    h, window = 1e-3, 11
    m = window // 2
    assert noise_gain(window, 2, h) == pytest.approx(
        1.0 / (h * np.sqrt(m * (m + 1) * (2 * m + 1) / 3))
    )
    assert noise_gain() == pytest.approx(95.35, abs=0.01)
    rng = np.random.default_rng(1)
    sigma = 1e-4
    t = np.arange(20000) * h
    q = rng.normal(0.0, sigma, (20000, 1))
    measured = velocity_from_positions(t, q, window, 2)[m:-m].std()
    assert measured == pytest.approx(noise_gain(window, 2, h) * sigma, rel=0.03)


def test_log_method_and_errors():
    t = _jittered(50)
    q = np.column_stack([t, 2 * t])
    log = JointLog.from_arrays(
        t, q, np.zeros((50, 2)) + np.arange(50)[:, None]
    ).with_velocity_from_positions(5, 1)
    np.testing.assert_allclose(log.dq, [[1.0, 2.0]] * 50, atol=1e-9)
    with pytest.raises(LogError, match="odd window >= 3"):
        velocity_from_positions(t, q, window=4)
    with pytest.raises(LogError, match="1 <= order < window"):
        velocity_from_positions(t, q, window=5, order=5)
    with pytest.raises(LogError, match="at least window = 11 samples, got 5"):
        velocity_from_positions(t[:5], q[:5])
