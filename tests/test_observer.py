"""The NDO: recovery of a constant disturbance, convergence in dt, stiffness, bad input."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import run_observer, run_plant

import ndo_pin
from ndo_pin.observers.nonlinear import NonlinearDisturbanceObserver

F_ARM = np.array([1.0, -2.0, 1.5])  # [N·m], a constant disturbance of the 3R arm


def _late_error(model, samples, **kwargs):
    estimates = run_observer(NonlinearDisturbanceObserver(model, **kwargs), samples)
    window = round(1.0 / samples.dt)
    return np.abs(estimates - samples.f_dis[1:])[-window:].max()


@pytest.fixture(scope="module")
def arm_run(arm3r):
    return run_plant(arm3r, lambda t, q, dq: F_ARM, 1e-3, 4.0)


def test_recovers_constant_disturbance_on_moving_arm(arm3r, arm_run):
    assert np.abs(arm_run.dq).max() > 0.5  # the arm really moves
    estimates = run_observer(NonlinearDisturbanceObserver(arm3r, gain=50.0), arm_run)
    np.testing.assert_allclose(estimates[-1], F_ARM, atol=5e-3)
    # Continuous-time error decays like ė = −L e: the start is far from the end.
    assert np.abs(estimates[0] - F_ARM).max() > 1.0


def test_error_is_first_order_in_dt(arm3r):
    errors = []
    for dt in (4e-3, 2e-3, 1e-3):
        samples = run_plant(arm3r, lambda t, q, dq: F_ARM, dt, 4.0)
        errors.append(_late_error(arm3r, samples, gain=50.0))
    ratios = np.array(errors[:-1]) / np.array(errors[1:])
    # Halving dt halves the error: rate 1 (measured 1.99–2.00).
    np.testing.assert_allclose(ratios, 2.0, rtol=0.1)


def test_coarse_dt_high_gain_momentum_bounded_explicit_diverges(arm3r):
    samples = run_plant(arm3r, lambda t, q, dq: F_ARM, 0.05, 4.0, substeps=100, kp=25, kd=10)
    estimates = run_observer(NonlinearDisturbanceObserver(arm3r, gain=2000.0), samples)
    error = np.abs(estimates - samples.f_dis[1:]).max(axis=1)
    assert np.all(np.isfinite(error))
    assert error.max() < 0.5 * np.abs(F_ARM).max()  # bounded: measured 0.38
    assert error[-20:].max() < 0.2  # converged to the step-average bias: measured 0.115
    explicit = NonlinearDisturbanceObserver(arm3r, gain=2000.0, method="explicit")
    explicit.reset(samples.q[0], samples.dq[0])
    growth = []
    for k in range(20):
        f_hat = explicit.update(samples.q[k + 1], samples.dq[k + 1], samples.tau[k], samples.dt)
        growth.append(np.abs(f_hat).max())
    # Explicit Euler multiplies the error by |1 − dt·λ(M⁻¹Y)| ≫ 1 per step: geometric growth.
    assert growth[-1] > 1e50
    assert growth[-1] > 100 * growth[-2]  # measured ×464 per step
    implicit = run_observer(
        NonlinearDisturbanceObserver(arm3r, gain=2000.0, method="implicit"), samples
    )
    # Stable but wrong: its error in stiff directions grows like dt·Y·q̈.
    assert np.abs(implicit - samples.f_dis[1:])[-20:].max() > 100 * error[-20:].max()


def test_stiff_seven_dof_arm_momentum_beats_implicit(xarm7):
    f_dis = np.linspace(-0.9, 0.9, xarm7.nv)
    samples = run_plant(xarm7, lambda t, q, dq: f_dis, 1e-3, 2.0)
    # Implicit Euler on ψ errs by ~dt·Y·q̈, growing with the gain; measured 24x and 977x.
    for gain, factor in ((50.0, 10.0), (2000.0, 300.0)):
        momentum = _late_error(xarm7, samples, gain=gain)
        implicit = _late_error(xarm7, samples, gain=gain, method="implicit")
        assert momentum < 0.01
        assert implicit > factor * momentum


def test_nq_differs_from_nv():
    model = ndo_pin.load_model("kinova")  # continuous joints: nq = 9, nv = 6
    assert model.nq != model.nv
    f_dis = np.full(model.nv, 0.02)  # its wrist is light: M's smallest eigenvalue ~1e-4
    samples = run_plant(model, lambda t, q, dq: f_dis, 1e-3, 2.0, amplitude=0.3)
    estimates = run_observer(NonlinearDisturbanceObserver(model, gain=50.0), samples)
    np.testing.assert_allclose(estimates[-1], f_dis, atol=2e-3)  # measured 1.2e-3


def test_first_update_primes_and_estimate_is_a_copy(arm3r):
    observer = NonlinearDisturbanceObserver(arm3r, gain=10.0)
    assert not observer.primed
    out = observer.update(np.zeros(3), np.zeros(3), np.ones(3), 1e-3)
    np.testing.assert_array_equal(out, np.zeros(3))
    assert observer.primed
    out[:] = 5.0
    observer.estimate[:] = 7.0
    np.testing.assert_array_equal(observer.estimate, np.zeros(3))


def test_caller_mutating_its_arrays_does_not_change_the_observer(arm3r):
    q, dq = np.zeros(3), np.zeros(3)
    a = NonlinearDisturbanceObserver(arm3r, gain=10.0)
    b = NonlinearDisturbanceObserver(arm3r, gain=10.0)
    a.update(q, dq, np.zeros(3), 1e-3)
    b.update(np.zeros(3), np.zeros(3), np.zeros(3), 1e-3)
    q[:] = 1.0
    np.testing.assert_array_equal(
        a.update([0.01, 0.0, 0.0], [0.1, 0.0, 0.0], [1.0, 2.0, 3.0], 1e-3),
        b.update([0.01, 0.0, 0.0], [0.1, 0.0, 0.0], [1.0, 2.0, 3.0], 1e-3),
    )


def test_reset_from_sample_and_estimate(arm3r):
    observer = NonlinearDisturbanceObserver(arm3r, gain=10.0)
    observer.reset([0.0, 0.1, 0.2], [0.0, 0.0, 0.0], estimate=[1.0, 2.0, 3.0])
    assert observer.primed
    np.testing.assert_array_equal(observer.estimate, [1.0, 2.0, 3.0])
    observer.reset()
    assert not observer.primed
    np.testing.assert_array_equal(observer.estimate, np.zeros(3))
    with pytest.raises(ndo_pin.InvalidInputError, match="both q and dq"):
        observer.reset(q=np.zeros(3))


def test_gain_matrix_and_scalar_agree(arm3r):
    x = np.tril(np.ones((3, 3)))
    a = NonlinearDisturbanceObserver(arm3r, gain=30.0)
    b = NonlinearDisturbanceObserver(arm3r, gain=30.0 * x)
    np.testing.assert_array_equal(a.gain, b.gain)
    with pytest.raises(ValueError):
        a.gain[0, 0] = 1.0  # read-only


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"q": np.zeros(2)}, r"q of shape \(3,\), got shape \(2,\)"),
        ({"dq": np.zeros((3, 1))}, r"dq of shape \(3,\), got shape \(3, 1\)"),
        ({"tau": "abc"}, "expected tau as 3 numbers"),
        ({"q": [0.0, np.nan, 0.0]}, "finite values in q, got nan at index 1"),
        ({"dq": [0.0, 0.0, np.inf]}, "finite values in dq, got inf at index 2"),
        ({"tau": [np.nan, 0.0, 0.0]}, "finite values in tau, got nan at index 0"),
        ({"dt": 0.0}, r"finite dt > 0 \[s\], got 0.0"),
        ({"dt": -1e-3}, "finite dt > 0"),
        ({"dt": float("nan")}, "finite dt > 0"),
        ({"dt": float("inf")}, "finite dt > 0"),
        ({"dt": [1e-3]}, "expected dt as a number"),
    ],
)
def test_bad_sample_is_rejected_and_state_untouched(arm3r, kwargs, match):
    observer = NonlinearDisturbanceObserver(arm3r, gain=50.0)
    observer.reset(np.zeros(3), np.zeros(3), estimate=[0.5, 0.5, 0.5])
    good = {"q": np.full(3, 0.01), "dq": np.full(3, 0.1), "tau": np.ones(3), "dt": 1e-3}
    with pytest.raises(ndo_pin.InvalidInputError, match=match):
        observer.update(**{**good, **kwargs})
    np.testing.assert_array_equal(observer.estimate, [0.5, 0.5, 0.5])
    # The previous sample is kept too: the next good update is the one it would have been.
    reference = NonlinearDisturbanceObserver(arm3r, gain=50.0)
    reference.reset(np.zeros(3), np.zeros(3), estimate=[0.5, 0.5, 0.5])
    np.testing.assert_array_equal(observer.update(**good), reference.update(**good))


@pytest.mark.parametrize(
    ("gain", "match"),
    [
        (0.0, "positive finite scalar gain c, got 0.0"),
        (-5.0, "positive finite scalar gain c, got -5.0"),
        (float("nan"), "positive finite scalar gain"),
        (float("inf"), "positive finite scalar gain"),
        (np.eye(2), r"shape \(3, 3\), got shape \(2, 2\)"),
        (np.ones(3), r"shape \(3, 3\), got shape \(3,\)"),
        (np.full((3, 3), np.nan), "finite gain matrix"),
        (np.ones((3, 3)), "singular"),
        (-np.eye(3), r"Y \+ Yᵀ positive definite"),
        ("fast", "positive float or an"),
    ],
)
def test_bad_gain(arm3r, gain, match):
    with pytest.raises(ndo_pin.GainError, match=match):
        NonlinearDisturbanceObserver(arm3r, gain=gain)


def test_bad_method(arm3r):
    with pytest.raises(ndo_pin.InvalidInputError, match="expected method in"):
        NonlinearDisturbanceObserver(arm3r, gain=1.0, method="rk4")


@pytest.mark.parametrize(
    "make",
    [
        lambda m, **kw: NonlinearDisturbanceObserver(m, 50.0, **kw),
        lambda m, **kw: NonlinearDisturbanceObserver(m, 5.0, "explicit", **kw),
        lambda m, **kw: ndo_pin.MomentumObserver(m, 30.0, **kw),
        lambda m, **kw: ndo_pin.LinearDisturbanceObserver(m, 40.0, **kw),
    ],
)
def test_known_friction_is_the_held_torque_minus_tau_f_at_the_intervals_start(arm3r, make):
    # Both entry points take τ_k − τ_f(q̇_k) off the torque, bit for bit what an observer
    # without friction computes from that torque.
    friction = ndo_pin.JointFriction([0.4, 0.3, 0.2], [0.1, 0.2, 0.05], [0.01, 0.0, -0.02])
    checked, lean, plain = (
        make(arm3r, friction=friction),
        make(arm3r, friction=friction),
        make(arm3r),
    )
    rng = np.random.default_rng(11)
    dq_prev = None
    for _ in range(30):
        q, dq, tau = rng.standard_normal(3), rng.standard_normal(3), rng.standard_normal(3)
        held = tau if dq_prev is None else tau - friction.torque(dq_prev)
        expected = plain.update(q, dq, held, 1e-3)
        np.testing.assert_array_equal(checked.update(q, dq, tau, 1e-3), expected)
        np.testing.assert_array_equal(lean.update_unchecked(q, dq, tau, 1e-3), expected)
        dq_prev = dq
