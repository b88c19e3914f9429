"""design_gain: certified, faster than the paper's shape at equal noise, noise figure measured."""

from __future__ import annotations

import dataclasses

import numpy as np
import pinocchio as pin
import pytest
from _spectra import rate as _rate

import ndo_pin
from ndo_pin.gain.units import joint_units

X = np.tril(np.ones((3, 3)))
BUDGET = float(np.linalg.norm(50.0 * X))  # ‖50·X‖_F = 122.5
CHEAP = {"n_samples": 16, "n_certify": 128}


@pytest.fixture(scope="module")
def design(arm3r):
    return ndo_pin.design_gain(arm3r, 1.0, noise=BUDGET, **CHEAP)


def test_same_noise_as_fifty_x_and_three_times_faster(arm3r, design):
    np.testing.assert_allclose(design.noise, BUDGET, rtol=1e-5)
    np.testing.assert_allclose(design.gain, design.gain.T, atol=1e-9)
    paper = ndo_pin.certify(arm3r, gain=50.0, dq_max=1.0)
    # Measured: 14.7 1/s against 4.28 (the independent SDP: about 15 against 4.4).
    assert design.decay_rate > 3.0 * paper.decay_rate
    assert design.decay_rate == design.certificate.decay_rate
    assert design.decay_rate <= design.sampled_rate
    assert "certify agrees" in design.status and design.solve_time > 0


def test_designed_rate_holds_on_independent_samples(arm3r, design):
    rng = np.random.default_rng(21)
    slowest = np.inf
    for _ in range(1000):
        q = rng.uniform(arm3r.lowerPositionLimit, arm3r.upperPositionLimit)
        slowest = min(slowest, _rate(arm3r, q, rng.choice([-1.0, 1.0], 3), design.gain))
    assert design.decay_rate <= slowest <= 1.1 * design.decay_rate


def test_paper_shape_at_a_budget_is_the_scaled_x(arm3r):
    paper = ndo_pin.design_gain(arm3r, 1.0, noise=BUDGET, shape="paper", **CHEAP)
    np.testing.assert_allclose(paper.gain, 50.0 * X, rtol=1e-4)  # the rate grows with c
    np.testing.assert_allclose(
        paper.decay_rate, ndo_pin.certify(arm3r, gain=paper.gain, dq_max=1.0).decay_rate, rtol=1e-9
    )


def test_required_rate_with_least_noise(arm3r):
    quiet = ndo_pin.design_gain(arm3r, 1.0, rate=10.0, **CHEAP)
    paper = ndo_pin.design_gain(arm3r, 1.0, rate=10.0, shape="paper", **CHEAP)
    diagonal = ndo_pin.design_gain(arm3r, 1.0, rate=10.0, shape="diagonal", **CHEAP)
    for d in (quiet, paper, diagonal):
        assert d.decay_rate >= 10.0
    np.testing.assert_allclose(np.triu(diagonal.gain, 1), 0.0, atol=1e-12)
    # symmetric ≤ diagonal (a subset) and far below c·X for the same certified rate
    assert quiet.noise <= diagonal.noise * (1 + 1e-3) and quiet.noise < 0.5 * paper.noise


def test_noise_figure_is_the_measured_feedthrough(arm3r, design):
    # White velocity noise σ on the measured q̇ at rest: f̂ = ψ + Y q̇ has RMS ≈ ‖Y‖_F σ (ψ
    # low-passes at the observer's ~20–50 1/s, against the 1 kHz sample rate).
    sigma, dt, steps = 0.01, 1e-3, 6000
    q = np.array([0.3, 0.5, -0.8])
    tau = ndo_pin.dynamics.gravity(arm3r, q)
    obs = ndo_pin.NonlinearDisturbanceObserver(arm3r, gain=design.gain)
    rng = np.random.default_rng(4)
    f_hat = np.array([obs.update(q, sigma * rng.standard_normal(3), tau, dt) for _ in range(steps)])
    measured = np.sqrt(np.mean(np.sum(f_hat[1000:] ** 2, axis=1)))
    np.testing.assert_allclose(measured, design.noise * sigma, rtol=0.1)


def test_frozen_result(design):
    with pytest.raises(dataclasses.FrozenInstanceError):
        design.decay_rate = 0.0
    with pytest.raises(ValueError):
        design.gain[0, 0] = 1.0
    assert design.velocity_noise.shape == (3,) and design.shape == "symmetric"


def _slider_arm():
    """A prismatic z slide carrying a revolute pendulum: mixed units."""
    model = pin.Model()
    slide = model.addJoint(0, pin.JointModelPZ(), pin.SE3.Identity(), "slide")
    model.appendBodyToJoint(slide, pin.Inertia.FromBox(4.0, 0.2, 0.2, 0.2), pin.SE3.Identity())
    arm = model.addJoint(slide, pin.JointModelRY(), pin.SE3.Identity(), "swing")
    rod = pin.Inertia(1.0, np.array([0.4, 0.0, 0.0]), np.diag([1e-3, 0.02, 0.02]))
    model.appendBodyToJoint(arm, rod, pin.SE3.Identity())
    model.lowerPositionLimit = np.array([-0.5, -np.pi])
    model.upperPositionLimit = np.array([0.5, np.pi])
    return model


def test_mixed_prismatic_and_revolute_per_joint_noise():
    model = _slider_arm()
    assert joint_units(model) == ["m", "rad"]
    sigma = np.array([0.002, 0.01])  # m/s on the slide, rad/s on the swing
    d = ndo_pin.design_gain(
        model, [0.5, 2.0], noise=1.0, velocity_noise=sigma, n_samples=16, n_certify=64
    )
    np.testing.assert_allclose(d.noise, np.linalg.norm(d.gain @ np.diag(sigma)), rtol=1e-12)
    np.testing.assert_allclose(d.noise, 1.0, rtol=1e-5)
    assert d.decay_rate > 0 and d.certificate.stable


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({}, "exactly one of noise= and rate="),
        ({"noise": 1.0, "rate": 1.0}, "exactly one of noise= and rate="),
        ({"noise": -1.0}, "positive finite noise or rate"),
        ({"rate": float("nan")}, "positive finite noise or rate"),
        ({"noise": 1.0, "shape": "full"}, "shape in"),
        ({"noise": 1.0, "velocity_noise": [1.0, 2.0]}, r"velocity_noise .* shape \(3,\)"),
        ({"noise": "1"}, "positive finite noise or rate"),
        ({"rate": True}, "positive finite noise or rate"),
        ({"noise": [1.0]}, "positive finite noise or rate"),
        ({"noise": 1.0, "agreement": float("nan")}, "agreement"),
        ({"noise": 1.0, "agreement": 1.0}, r"agreement in \[0, 1\)"),
        ({"noise": 1.0, "n_samples": 8.0}, "n_samples as an integer from 1 to 4096"),
        ({"noise": 1.0, "n_certify": 0}, "n_certify as an integer from 1 to 1048576"),
        ({"noise": 1.0, "seed": -1}, "seed as an integer >= 0"),
    ],
)
def test_bad_arguments(arm3r, kwargs, match):
    with pytest.raises(ndo_pin.InvalidInputError, match=match):
        ndo_pin.design_gain(arm3r, 1.0, **kwargs)


def test_unreachable_rate_is_an_error(arm3r):
    with pytest.raises(
        ndo_pin.InvalidInputError,
        match=r"the gain SDP is \w+: no diagonal gain for rate 1000000000\.0 1/s at dq_max",
    ):
        ndo_pin.design_gain(arm3r, 1.0, rate=1e9, shape="diagonal", **CHEAP)


def test_model_by_name_and_bad_model():
    with pytest.raises(ndo_pin.InvalidInputError, match="int"):
        ndo_pin.design_gain(3, 1.0, noise=1.0)
    d = ndo_pin.design_gain("arm3r", 1.0, noise=BUDGET, shape="paper", **CHEAP)
    np.testing.assert_allclose(d.gain, 50.0 * X, rtol=1e-4)


@pytest.mark.parametrize("shape", ["symmetric", "diagonal", "paper"])
@pytest.mark.parametrize("given", ["noise", "rate"])
def test_the_conic_form_is_the_sdp_cvxpy_solves(shape, given):
    # Two ways to one SDP: ndo_pin.gain.sdp packs the LMIs by hand; cvxpy canonicalises them.
    import cvxpy as cp

    from ndo_pin.gain.sdp import gain_basis, solve_gain_sdp

    rng = np.random.default_rng(3)
    nv, m = 3, 12
    roots = rng.normal(size=(m, nv, nv))
    masses = roots @ roots.transpose(0, 2, 1) + 0.5 * np.eye(nv)
    mdots = rng.normal(size=(m, nv, nv))
    mdots = mdots + mdots.transpose(0, 2, 1)
    sigma = np.array([1.0, 0.5, 2.0])
    budget, rate = (30.0, None) if given == "noise" else (None, 2.0)
    gain, beta, status = solve_gain_sdp(mdots, masses, sigma, shape, budget, rate)

    basis = gain_basis(nv, shape)
    x = cp.Variable(len(basis))
    Y = sum(x[i] * basis[i] for i in range(len(basis)))
    b = cp.Variable() if rate is None else rate
    lmis = [(Y + Y.T - mdot - 2 * b * mass) >> 0 for mdot, mass in zip(mdots, masses, strict=True)]
    noise = cp.norm(Y @ np.diag(sigma), "fro")
    if rate is None:
        problem = cp.Problem(cp.Maximize(b), [*lmis, noise <= budget])
    else:
        problem = cp.Problem(cp.Minimize(noise), lmis)
    problem.solve(solver=cp.CLARABEL)
    assert status == problem.status == "optimal"
    # the optimal value to the solver's tolerance; the gain only to its square root, as the
    # objective is flat near the optimum (and, for a budget, the optimal Y need not be unique)
    expected = np.tensordot(x.value, basis, axes=1)
    np.testing.assert_allclose(gain, expected, atol=2e-3 * np.abs(expected).max())
    if rate is None:
        np.testing.assert_allclose(beta, b.value, rtol=1e-6)
        np.testing.assert_allclose(np.linalg.norm(gain * sigma), budget, rtol=1e-6)
    else:
        np.testing.assert_allclose(np.linalg.norm(gain * sigma), problem.value, rtol=1e-6)
    # every LMI holds at the answer (up to the solver's tolerance)
    for mdot, mass in zip(mdots, masses, strict=True):
        lowest = np.linalg.eigvalsh(gain + gain.T - mdot - 2 * beta * mass).min()
        assert lowest > -1e-6 * np.abs(mdot).max()
