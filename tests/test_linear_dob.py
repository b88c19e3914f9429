"""LinearDisturbanceObserver: Q-filter responses, rigid-body vs decoupled nominal, noise, checks."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from ndo_pin.comparison.arms import arm3r
from ndo_pin.comparison.motion import SinusoidalMotion
from ndo_pin.errors import GainError, InvalidInputError
from ndo_pin.observers.base import DisturbanceObserver
from ndo_pin.observers.linear_dob import LinearDisturbanceObserver
from ndo_pin.observers.nonlinear import NonlinearDisturbanceObserver

OMEGA = 45.0  # [rad/s]


@pytest.fixture(scope="module")
def model():
    return arm3r().model


def at_rest(model, observer, force, dt, steps):
    q = np.array([0.3, 0.4, -0.7])
    tau = pin.computeGeneralizedGravity(model, model.createData(), q) - force
    observer.update(q, np.zeros(3), tau, dt)
    return np.array([observer.update(q, np.zeros(3), tau, dt) for _ in range(steps)])


def test_first_order_step_response_is_exact(model):
    force, dt = np.array([2.0, -1.0, 0.5]), 1e-3
    out = at_rest(model, LinearDisturbanceObserver(model, OMEGA, order=1), force, dt, 50)
    k = np.arange(1, 51)[:, None]
    np.testing.assert_allclose(out, force * -np.expm1(-OMEGA * k * dt), rtol=1e-12, atol=1e-13)


def test_second_order_step_response_follows_the_continuous_q_filter(model):
    force, dt = np.array([2.0, -1.0, 0.5]), 1e-4
    out = at_rest(model, LinearDisturbanceObserver(model, OMEGA, order=2), force, dt, 2000)
    t = dt * np.arange(1, 2001)[:, None]
    continuous = force * (1.0 - np.exp(-OMEGA * t) * (1.0 + OMEGA * t))
    # The held-input cascade is one sample ahead of the continuous filter: gap ≤ ω·dt·|f|/e.
    np.testing.assert_allclose(out, continuous, atol=OMEGA * dt * 2.0 / np.e)
    # At t = 0.2 s = 9/ω the continuous response is short of f by e⁻⁹(1 + 9) = 1.2e-3 of it.
    np.testing.assert_allclose(out[-1], force, rtol=1.5e-3)


def test_stable_for_any_dt(model):
    force = np.array([2.0, -1.0, 0.5])
    out = at_rest(model, LinearDisturbanceObserver(model, 1e5, order=2), force, 0.5, 3)
    np.testing.assert_allclose(out[-1], force, rtol=1e-12)


def test_rigid_body_nominal_estimates_f_dis_and_decoupled_does_not(model):
    motion = SinusoidalMotion(model, [0.2, 0.3, -0.4], [0.8, 0.6, 0.9], [1.3, 2.1, 2.9])
    force = np.array([1.0, -2.0, 0.5])
    dt, steps = 1e-3, 1000
    observers = {
        "rigid": LinearDisturbanceObserver(model, OMEGA),
        "decoupled": LinearDisturbanceObserver(model, OMEGA, nominal="decoupled"),
    }
    for obs in observers.values():
        obs.update(*motion.state(0.0)[:2], np.zeros(3), dt)
    for k in range(steps):
        q, dq, _ = motion.state((k + 1) * dt)
        tau = motion.held_torque(k * dt, dt, lambda t: force)
        estimates = {name: obs.update(q, dq, tau, dt) for name, obs in observers.items()}
    # The Q-filter lag on a constant f_dis is gone after 1 s; what stays is the first-order
    # error of the left-point residual M(q_k)Δq̇/dt + n(q_k, q̇_k), measured 2.7e-2 N·m
    # at 1 kHz (the momentum observer's trapezoidal balance is second order).
    np.testing.assert_allclose(estimates["rigid"], force, atol=5e-2)
    # The decoupled DOB reports gravity and coupling as disturbance: tens of N·m off.
    assert np.abs(estimates["decoupled"] - force).max() > 5.0


def test_second_order_q_attenuates_velocity_noise_more_than_first_order(model):
    rng = np.random.default_rng(5)
    q, dt = np.array([0.3, 0.4, -0.7]), 1e-3
    tau = pin.computeGeneralizedGravity(model, model.createData(), q)
    observers = [LinearDisturbanceObserver(model, OMEGA, order=n) for n in (1, 2)]
    outs = [[], []]
    for _ in range(3000):
        dq = rng.normal(0.0, 1e-2, 3)  # white velocity noise, σ = 0.01 rad/s
        for obs, out in zip(observers, outs, strict=True):
            out.append(obs.update(q, dq, tau, dt))
    spread = [np.std(np.array(out)[500:], axis=0).max() for out in outs]
    # First order passes ω·M·noise straight through; the second order has no feedthrough
    # of the differentiated velocity (measured ratio 9.2 here).
    assert spread[0] > 4.0 * spread[1]


def test_order_one_rigid_body_matches_the_ndo_with_y_equal_omega_m_at_small_dt(model):
    """Same structure, L = ω I vs L = Y M⁻¹: equal when Y = ω M (frozen at rest)."""
    q = np.array([0.3, 0.4, -0.7])
    mass = pin.crba(model, model.createData(), q)
    force, dt = np.array([2.0, -1.0, 0.5]), 1e-5
    dob = at_rest(model, LinearDisturbanceObserver(model, OMEGA, order=1), force, dt, 2000)
    ndo = at_rest(model, NonlinearDisturbanceObserver(model, OMEGA * mass), force, dt, 2000)
    # exp(−ω dt) vs 1/(1 + ω dt) per step differ by (ω dt)²/2: after 2000 steps ≤ 1e-4 |f|.
    np.testing.assert_allclose(dob, ndo, atol=2e-4)


def test_interface_and_rejected_sample_keeps_the_filter_state(model):
    observer = LinearDisturbanceObserver(model, OMEGA)
    twin = LinearDisturbanceObserver(model, OMEGA)
    assert isinstance(observer, DisturbanceObserver)
    q, dq, tau = np.array([0.1, 0.2, 0.3]), np.array([0.5, -0.2, 0.1]), np.ones(3)
    for obs in (observer, twin):
        obs.update(q, dq, tau, 1e-3)
        obs.update(q, 1.1 * dq, tau, 1e-3)
    with pytest.raises(InvalidInputError, match="finite"):
        observer.update(q, [np.inf, 0.0, 0.0], tau, 1e-3)
    np.testing.assert_array_equal(
        observer.update(q, 1.2 * dq, tau, 1e-3), twin.update(q, 1.2 * dq, tau, 1e-3)
    )
    observer.reset(q, dq, estimate=[1.0, 2.0, 3.0])
    np.testing.assert_allclose(
        observer.update(
            q, dq, pin.rnea(model, model.createData(), q, dq, np.zeros(3)) - [1, 2, 3], 1e-3
        ),
        [1.0, 2.0, 3.0],
        rtol=1e-12,
    )


@pytest.mark.parametrize(
    ("kwargs", "error", "message"),
    [
        ({"bandwidth": 0.0}, GainError, "positive finite bandwidth"),
        ({"bandwidth": "wide"}, GainError, "as a number"),
        ({"order": 3}, InvalidInputError, "order of 1 or 2"),
        ({"nominal": "linear"}, InvalidInputError, "nominal in"),
        ({"nominal": "decoupled", "q_ref": [0.0]}, InvalidInputError, r"shape \(3,\)"),
    ],
)
def test_constructor_validation(model, kwargs, error, message):
    with pytest.raises(error, match=message):
        LinearDisturbanceObserver(model, **kwargs)


@pytest.mark.parametrize("nominal", ["rigid_body", "decoupled"])
def test_update_unchecked_advances_the_stages_like_update(model, nominal):
    checked = LinearDisturbanceObserver(model, OMEGA, nominal=nominal)
    lean = LinearDisturbanceObserver(model, OMEGA, nominal=nominal)
    rng = np.random.default_rng(3)
    for _ in range(20):
        q, dq, tau = rng.standard_normal(3), rng.standard_normal(3), rng.standard_normal(3)
        np.testing.assert_array_equal(
            lean.update_unchecked(q, dq, tau, 1e-3), checked.update(q, dq, tau, 1e-3)
        )
        np.testing.assert_array_equal(lean.stages, checked.stages)
    stages = lean.stages
    with pytest.raises(InvalidInputError, match="finite"):
        lean.update_unchecked(q, dq, np.array([np.nan, 0.0, 0.0]), 1e-3)
    np.testing.assert_array_equal(lean.stages, stages)
