"""bandwidth: poles of Y M(q)⁻¹, and the measured step-response settling inside their range."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pinocchio as pin
import pytest

import ndo_pin
from ndo_pin.comparison import arms, metrics, scenarios


def test_gain_proportional_to_mass_has_one_pole(arm3r):
    q = np.array([0.3, 0.5, -0.8])
    y = 40.0 * pin.crba(arm3r, arm3r.createData(), q)
    b = ndo_pin.bandwidth(arm3r, y, q)
    np.testing.assert_allclose(b.poles, 40.0, rtol=1e-12)
    np.testing.assert_allclose(b.settling_time, math.log(20.0) / 40.0, rtol=1e-12)
    np.testing.assert_allclose(b.settling_range, (math.log(20.0) / 40.0,) * 2, rtol=1e-9)
    np.testing.assert_allclose(b.eigenvector_condition, 1.0, rtol=1e-9)


def test_poles_are_those_of_m_inverse_y(arm3r):
    qs = np.array([[0.0, 0.2, 0.4], [1.0, -0.5, 1.2]])
    b = ndo_pin.bandwidth(arm3r, 50.0, qs)
    x = np.tril(np.ones((3, 3)))
    for q, poles in zip(qs, b.poles, strict=True):
        mass = pin.crba(arm3r, arm3r.createData(), q)
        other = np.sort(np.linalg.eigvals(np.linalg.solve(mass, 50.0 * x)).real)
        np.testing.assert_allclose(poles, other, rtol=1e-9)
    assert b.slowest == b.poles[:, 0].min() and b.fastest == b.poles[:, -1].max()
    with pytest.raises(dataclasses.FrozenInstanceError):
        b.slowest = 0.0


@pytest.mark.parametrize("arm", [arms.arm3r, arms.panda_arm], ids=["arm3r", "panda"])
def test_measured_step_settling_lies_in_the_predicted_range(arm):
    arm = arm()
    q_hold = np.array(scenarios.HOLD_POSES[arm.name])
    gains = {
        "paper": 50.0 if arm.model.nv == 3 else 100.0,
        "mass-shaped": 40.0 * pin.crba(arm.model, arm.model.createData(), q_hold),
    }
    observers = {
        k: (lambda m, g=g: ndo_pin.NonlinearDisturbanceObserver(m, gain=g))
        for k, g in gains.items()
    }
    run = scenarios.step_wrench(arm, np.array([5.0, -3.0, 4.0, 0.3, 0.2, -0.1]), observers)
    for label, gain in gains.items():
        low, high = ndo_pin.bandwidth(arm.model, gain, run.q).settling_range
        measured = metrics.settling_time(run, label)
        assert low <= measured <= high, (label, low, measured, high)
    # The mass-shaped gain's single pole: measured 0.075 s on both arms against ln(20)/40.
    np.testing.assert_allclose(
        metrics.settling_time(run, "mass-shaped"), math.log(20.0) / 40.0, rtol=0.05
    )


@pytest.mark.parametrize("q", [np.zeros(2), np.full(3, np.nan), np.zeros((0, 3))])
def test_bad_poses(arm3r, q):
    with pytest.raises(ndo_pin.InvalidInputError, match=r"q_samples of shape \(P, 3\)"):
        ndo_pin.bandwidth(arm3r, 50.0, q)


@pytest.mark.parametrize("q", [["a", "b", "c"], [0.0, 1j, 0.0], [True, False, True]])
def test_poses_that_are_not_real_numbers(arm3r, q):
    with pytest.raises(ndo_pin.InvalidInputError, match=r"q_samples as numbers \(real"):
        ndo_pin.bandwidth(arm3r, 50.0, q)


def test_model_by_name_and_bad_model():
    by_name = ndo_pin.bandwidth("arm3r", 50.0, np.zeros(3))
    assert by_name.poles.shape == (1, 3)
    with pytest.raises(ndo_pin.InvalidInputError, match="int"):
        ndo_pin.bandwidth(3, 50.0, np.zeros(3))
