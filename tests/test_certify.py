"""The stability certificate: sound (never exceeded), tight, and its decay rate holds."""

from __future__ import annotations

import dataclasses

import numpy as np
import pinocchio as pin
import pytest
from _spectra import rate as _rate

import ndo_pin
from ndo_pin.certificate import VelocityBox
from ndo_pin.certify import certify
from ndo_pin.models.arm3r import eq22_bound

X = np.tril(np.ones((3, 3)))


def _threshold(model, q, dq, shape=X):
    """λ_max((Y₀ + Y₀ᵀ)⁻¹ Ṁ) by a plain eigenvalue call, independent of certify's whitening."""
    c = pin.computeCoriolisMatrix(model, model.createData(), q, dq)
    return np.linalg.eigvals(np.linalg.solve(shape + shape.T, c + c.T)).real.max()


@pytest.fixture(scope="module")
def cert1(arm3r):
    return certify(arm3r, gain=50.0, dq_max=[1.0, 1.0, 1.0])


def test_never_exceeded_on_independent_samples_and_tight(arm3r, cert1):
    rng = np.random.default_rng(123)
    lower, upper = arm3r.lowerPositionLimit, arm3r.upperPositionLimit
    worst = 0.0
    for _ in range(3000):
        q = rng.uniform(lower, upper)
        # Interior velocities and vertices of the box both.
        dq = rng.choice([-1.0, 1.0], size=3) * (1.0 if rng.random() < 0.5 else rng.random(3))
        worst = max(worst, _threshold(arm3r, q, dq))
    assert worst <= cert1.c_min
    assert cert1.c_min <= 1.05 * worst  # a few percent conservative at most (2% margin)
    assert cert1.c_found <= cert1.c_min


def test_threshold_is_attained_below_c_found(arm3r, cert1):
    # Just below c_found, V̇ = −zᵀ(sB − Ṁ)z is positive for some z at the worst point.
    c = pin.computeCoriolisMatrix(arm3r, arm3r.createData(), cert1.worst_q, cert1.worst_dq)
    s = 0.99 * cert1.c_found
    assert np.linalg.eigvalsh(s * (X + X.T) - (c + c.T))[0] < 0
    np.testing.assert_allclose(
        _threshold(arm3r, cert1.worst_q, cert1.worst_dq), cert1.c_found, rtol=1e-9
    )


def test_below_paper_eq22_and_linear_in_velocity_bound(arm3r, cert1):
    for d in (1.0, 2.0, 3.0):
        cert = certify(arm3r, gain=50.0, dq_max=d)
        np.testing.assert_allclose(cert.c_min, d * cert1.c_min, rtol=1e-3)
        assert cert.c_min < 0.5 * eq22_bound((d, d, d))  # measured 5.56 vs 11.99 at 1 rad/s


def test_stable_flag_and_matrix_gain(arm3r, cert1):
    assert cert1.stable and cert1.decay_rate > 0
    weak = certify(arm3r, gain=0.5 * cert1.c_found, dq_max=1.0)
    assert not weak.stable and weak.decay_rate == 0.0
    matrix = certify(arm3r, gain=50.0 * X, dq_max=1.0)
    np.testing.assert_allclose(matrix.c_min, cert1.c_min / 50.0, rtol=1e-9)
    assert matrix.scale == 1.0 and matrix.stable


def test_norm_bound_path_is_sound_and_more_conservative(arm3r, cert1):
    bound = certify(arm3r, gain=50.0, dq_max=1.0, max_vertex_dof=2)
    assert not bound.exact_in_velocity
    assert bound.c_min >= cert1.c_min


def test_decay_rate_never_undercut_on_independent_samples_and_tight(arm3r, cert1):
    rng = np.random.default_rng(7)
    slowest = np.inf
    for _ in range(3000):
        q = rng.uniform(arm3r.lowerPositionLimit, arm3r.upperPositionLimit)
        dq = rng.choice([-1.0, 1.0], size=3) * (1.0 if rng.random() < 0.5 else rng.random(3))
        slowest = min(slowest, _rate(arm3r, q, dq, 50.0 * X))
    assert cert1.decay_rate <= slowest
    assert slowest <= 1.05 * cert1.decay_rate  # measured 4.376 vs 4.276 1/s (2.3 %)
    # The independent estimate of the generalized eigenvalue: about 4.4 1/s.
    np.testing.assert_allclose(slowest, 4.4, atol=0.1)


def test_decay_rate_is_the_margin_shrunk_rate_at_its_point(arm3r, cert1):
    shrunk = 50.0 / (1.0 + cert1.margin) * X
    np.testing.assert_allclose(
        _rate(arm3r, cert1.rate_q, cert1.rate_dq, shrunk), cert1.decay_rate, rtol=1e-9
    )
    # The tight rate beats the old bound (s − c_min)·λ_min(B)/(2 m_max) of this module.
    b_min = np.linalg.eigvalsh(X + X.T)[0]
    old = (50.0 - cert1.c_min) * b_min / (2.0 * cert1.mass_eigenvalue_bounds[1])
    assert cert1.decay_rate > old  # 4.28 vs 3.71 1/s


def test_decay_rate_holds_along_a_trajectory(arm3r):
    cert = certify(arm3r, gain=20.0, dq_max=1.0)
    data = arm3r.createData()
    gain = 20.0 * X
    m_low, m_high = cert.mass_eigenvalue_bounds
    kappa = np.linalg.cond(gain) * np.sqrt(m_high / m_low)
    e = np.array([3.0, -2.0, 1.0])
    e0 = np.linalg.norm(e)

    def q_of(t):  # |q̇ᵢ| ≤ 0.95 rad/s, inside the certified box
        return np.array([np.sin(0.95 * t), 0.6 * np.sin(1.5 * t + 1), 0.9 * np.cos(1.05 * t)])

    def m_norm(t, e):  # ‖z‖_M, z = Y⁻¹ e: the norm the rate is stated in
        z = np.linalg.solve(gain, e)
        return np.sqrt(z @ pin.crba(arm3r, data, q_of(t)) @ z)

    def rhs(t, e):
        return -gain @ np.linalg.solve(pin.crba(arm3r, data, q_of(t)), e)

    v0, h, steps = m_norm(0.0, e), 1e-4, 10000
    for k in range(steps):
        t = k * h
        k1 = rhs(t, e)
        k2 = rhs(t + h / 2, e + h / 2 * k1)
        k3 = rhs(t + h / 2, e + h / 2 * k2)
        k4 = rhs(t + h, e + h * k3)
        e = e + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        if k % 500 == 499:
            bound = np.exp(-cert.decay_rate * (t + h))
            assert m_norm(t + h, e) <= bound * v0
            assert np.linalg.norm(e) <= kappa * bound * e0


def test_eigenvalue_gradient_matches_finite_differences(ur5):
    box = VelocityBox(ur5, np.ones(6))
    rng = np.random.default_rng(3)
    q, dq = pin.randomConfiguration(ur5), rng.choice([-1.0, 1.0], 6)
    offset = 30.0 * (np.tril(np.ones((6, 6))) + np.triu(np.ones((6, 6))))
    for a_matrix, metric in ((np.zeros((6, 6)), 2.0 * np.eye(6)), (offset, None)):
        h, x, c = box.pencil(q, dq, a_matrix, metric)
        grad = box.gradient(q, dq, x, h, c, metric is None)
        step, numeric = 1e-5, np.empty(6)
        for k in range(6):
            plus = box.pencil(q + step * np.eye(6)[k], dq, a_matrix, metric)[0]
            minus = box.pencil(q - step * np.eye(6)[k], dq, a_matrix, metric)[0]
            numeric[k] = (plus - minus) / (2 * step)
        np.testing.assert_allclose(grad, numeric, rtol=1e-4, atol=1e-5 * np.abs(numeric).max())


def test_vertex_ascent_is_attained_and_below_exhaustive(ur5):
    box = VelocityBox(ur5, np.full(6, 0.7), seed=1)
    qs = [pin.randomConfiguration(ur5) for _ in range(40)]
    terms = np.array([box.terms(q) for q in qs])
    exact, _ = box.exact(terms, None)
    ascent, vertices = box.ascent(terms, None, box.random_vertices((40, 3)))
    assert np.all(ascent <= exact + 1e-12)
    assert np.mean(ascent >= exact - 1e-9) > 0.5  # finds the true vertex most of the time
    for i in (0, 7, 21):
        top = np.linalg.eigvalsh(np.einsum("v,vij->ij", vertices[i], terms[i]))[-1]
        np.testing.assert_allclose(ascent[i], top, rtol=1e-12)
    np.testing.assert_allclose(np.abs(vertices), 0.7)


def test_result_is_frozen_with_shapes(cert1):
    with pytest.raises(dataclasses.FrozenInstanceError):
        cert1.c_min = 0.0
    assert cert1.worst_q.shape == (3,) and cert1.worst_dq.shape == (3,)


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"dq_max": [1.0, 1.0]}, ndo_pin.InvalidInputError, r"shape \(3,\)"),
        ({"dq_max": 0.0}, ndo_pin.InvalidInputError, "positive finite"),
        ({"dq_max": [1.0, np.nan, 1.0]}, ndo_pin.InvalidInputError, "positive finite"),
        ({"margin": -0.1}, ndo_pin.InvalidInputError, "margin >= 0"),
        ({"gain": -1.0}, ndo_pin.GainError, "positive finite scalar"),
    ],
)
def test_bad_arguments(arm3r, kwargs, error, match):
    with pytest.raises(error, match=match):
        certify(arm3r, **{"gain": 50.0, "dq_max": 1.0, **kwargs})


def test_seven_dof_arm_exact_vertices():
    model = ndo_pin.load_model("xarm7")
    cert = certify(model, gain=50.0, dq_max=1.0, n_samples=128, n_refine=2)
    assert cert.exact_in_velocity and cert.c_min > 0
    rng = np.random.default_rng(5)
    for _ in range(200):
        q = pin.normalize(model, rng.uniform(model.lowerPositionLimit, model.upperPositionLimit))
        assert _threshold(model, q, rng.choice([-1.0, 1.0], 7), np.tril(np.ones((7, 7)))) <= (
            cert.c_min
        )


@pytest.fixture(scope="module")
def ur5():
    return ndo_pin.load_model("ur5")


def _panda_without_fingers():
    model = ndo_pin.load_model("panda")
    fingers = [model.getJointId(f"panda_finger_joint{i}") for i in (1, 2)]
    return pin.buildReducedModel(model, fingers, pin.neutral(model))


@pytest.mark.parametrize("name", ["panda_without_fingers", "tiago_no_hand"])
def test_seven_and_twelve_dof_sound_on_independent_samples(name):
    # tiago_no_hand: nv = 12 (prismatic torso, 7-DOF arm, head, two continuous wheels).
    model = (
        _panda_without_fingers() if name == "panda_without_fingers" else ndo_pin.load_model(name)
    )
    cert = certify(model, gain=50.0, dq_max=1.0, n_samples=256, n_refine=4)
    assert cert.exact_in_velocity and cert.stable and cert.decay_rate > 0
    gain = 50.0 * np.tril(np.ones((model.nv, model.nv)))
    rng = np.random.default_rng(11)
    for _ in range(150):
        q = pin.randomConfiguration(model)
        dq = rng.choice([-1.0, 1.0], model.nv)
        assert _threshold(model, q, dq, gain / 50.0) <= cert.c_min
        assert _rate(model, q, dq, gain) >= cert.decay_rate


def test_bench_certify_row_and_table():
    from ndo_pin.bench.certify import bench_certify, format_certify
    from ndo_pin.bench.certify_before import threshold_before

    (row,) = bench_certify(("arm3r",), repeat=1)
    assert row.nv == 3 and row.certify_s > 0 and row.before_s > 0
    np.testing.assert_allclose(row.decay_rate, 4.276, atol=5e-3)
    assert row.designed_rate > 3 * row.decay_rate
    table = format_certify([row])
    assert table.count("\n") == 2 and "| arm3r | 3 |" in table
    # The yardstick is the old search: the same threshold within the new search's reach.
    cert = certify(ndo_pin.load_model("arm3r"), gain=50.0, dq_max=1.0)
    np.testing.assert_allclose(
        threshold_before(ndo_pin.load_model("arm3r")), cert.c_found, rtol=1e-3
    )
