"""MomentumObserver: NDO equivalence at p = K M q̇, exact lag, any-dt stability, input checks."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from scipy.integrate import solve_ivp

from ndo_pin.comparison.arms import arm3r, panda_arm
from ndo_pin.comparison.motion import SinusoidalMotion
from ndo_pin.errors import GainError, InvalidInputError
from ndo_pin.observers.base import DisturbanceObserver
from ndo_pin.observers.momentum import MomentumObserver, momentum_gain, momentum_terms

K = 20.0  # [1/s]
T_END = 1.0  # [s]


@pytest.fixture(scope="module")
def model():
    return arm3r().model


@pytest.fixture(scope="module")
def motion(model):
    return SinusoidalMotion(model, [0.2, 0.3, -0.4], [0.8, 0.6, 0.9], [1.3, 2.1, 2.9])


def smooth_disturbance(t: float) -> np.ndarray:
    return np.array([1.0, -2.0, 0.5]) * np.sin(2.0 * t)


def ndo_with_momentum_gain(model, motion, keep_mdot: bool):
    """The NDO ψ-form (10)–(11) with p(q, q̇) = K M(q) q̇, integrated to 1e-10 by RK45.

    With a q-dependent p, ṗ = K M q̈ + K Ṁ q̇, so ψ̇ = −Kψ + K(C q̇ + G − τ − p) − K Ṁ q̇ with
    Ṁ = C + Cᵀ. ``keep_mdot=False`` drops the last term: eq. (10) applied verbatim.
    """
    data = model.createData()

    def rhs(t, psi):
        q, dq, _ = motion.state(t)
        coriolis = pin.computeCoriolisMatrix(model, data, q, dq)
        nle = coriolis.dot(dq) + pin.computeGeneralizedGravity(model, data, q)
        p = K * pin.crba(model, data, q).dot(dq)
        out = -K * psi + K * (nle - motion.torque(t, smooth_disturbance) - p)
        return out - K * (coriolis + coriolis.T).dot(dq) if keep_mdot else out

    q, dq, _ = motion.state(0.0)
    psi0 = -K * pin.crba(model, data, q).dot(dq)  # f̂(0) = 0, like the observer
    solution = solve_ivp(rhs, (0.0, T_END), psi0, rtol=1e-10, atol=1e-10, dense_output=True)

    def estimate(t):
        q, dq, _ = motion.state(t)
        return solution.sol(t) + K * pin.crba(model, data, q).dot(dq)

    return estimate


def run_on_motion(observer, motion, disturbance, dt, t_end):
    q, dq, _ = motion.state(0.0)
    observer.update(q, dq, np.zeros_like(dq), dt)
    times, estimates = [], []
    for k in range(round(t_end / dt)):
        q, dq, _ = motion.state((k + 1) * dt)
        estimates.append(observer.update(q, dq, motion.held_torque(k * dt, dt, disturbance), dt))
        times.append((k + 1) * dt)
    return np.array(times), np.array(estimates)


def test_equals_ndo_with_p_equal_k_m_dq_and_needs_the_mdot_term(model, motion):
    exact = ndo_with_momentum_gain(model, motion, keep_mdot=True)
    verbatim = ndo_with_momentum_gain(model, motion, keep_mdot=False)
    errors = {}
    for dt in (2e-3, 1e-3):
        times, estimates = run_on_motion(
            MomentumObserver(model, K), motion, smooth_disturbance, dt, T_END
        )
        errors[dt] = max(np.abs(e - exact(t)).max() for t, e in zip(times, estimates, strict=True))
    drift = max(np.abs(e - verbatim(t)).max() for t, e in zip(times, estimates, strict=True))
    # Second-order discretization: halving dt cuts the gap ~4× (measured 4.0); at 1 kHz it is
    # ~1.6e-5 N·m, while dropping K Ṁ q̇ is off by ~8.8 N·m (Ṁ q̇ reaches that here).
    assert errors[1e-3] < 5e-5
    assert errors[2e-3] / errors[1e-3] > 3.0
    assert drift > 1.0
    assert drift > 1e4 * errors[1e-3]


def test_constant_disturbance_at_rest_settles_exactly_as_one_minus_exp(model):
    q = np.array([0.3, 0.4, -0.7])
    force = np.array([2.0, -1.0, 0.5])
    gravity = pin.computeGeneralizedGravity(model, model.createData(), q)
    gains = np.array([5.0, 20.0, 80.0])
    for dt in (1e-3, 0.5):  # 0.5 s: k·dt = 40, still exact and stable
        observer = MomentumObserver(model, gains)
        observer.update(q, np.zeros(3), gravity - force, dt)
        for k in range(1, 6):
            estimate = observer.update(q, np.zeros(3), gravity - force, dt)
            np.testing.assert_allclose(
                estimate, force * -np.expm1(-gains * k * dt), rtol=1e-12, atol=1e-12
            )


def test_full_gain_matrix_and_huge_gain_times_dt_stay_stable(model, motion):
    """k·dt = 1e4: the estimate is the interval's average disturbance, not a blow-up."""
    matrix = np.array([[3.0, 1.0, 0.0], [-1.0, 2.0, 0.5], [0.0, 0.0, 1.0]]) * 1e3
    times, estimates = run_on_motion(
        MomentumObserver(model, matrix), motion, smooth_disturbance, 0.01, 1.0
    )
    times, fast = run_on_motion(MomentumObserver(model, 1e6), motion, smooth_disturbance, 0.01, 1.0)
    truth = np.array([smooth_disturbance(t - 0.005) for t in times])
    # Average over a 10 ms interval vs its mid-point value: ≤ ‖f̈‖dt²/24 ≈ 1e-5; the
    # trapezoidal ∫β adds O(dt²·β̈): measured 1.8e-3 N·m on this motion.
    np.testing.assert_allclose(fast, truth, atol=5e-3)
    np.testing.assert_allclose(estimates[-50:], truth[-50:], atol=5e-3)


def test_accurate_on_the_stiff_seven_dof_arm():
    arm = panda_arm()
    nv = arm.model.nv
    center = np.array([0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8])
    motion = SinusoidalMotion(arm.model, center, np.full(nv, 0.3), np.linspace(1.0, 3.0, nv))

    def disturbance(t):
        return np.linspace(2.0, -1.0, nv) * (1.0 - np.exp(-5.0 * t))

    gain = 100.0
    times, estimates = run_on_motion(
        MomentumObserver(arm.model, gain), motion, disturbance, 1e-3, 0.8
    )
    # A ramp-like f lags by ḟ/k; after 0.8 s ḟ ≤ 2·5·e^-4 ≈ 0.18 N·m/s: lag ≤ 2e-3 N·m
    # (measured 1.9e-3; M's eigenvalues here span 0.006–2.7 kg·m²).
    np.testing.assert_allclose(estimates[-1], disturbance(times[-1]), atol=5e-3)


def test_is_a_disturbance_observer_and_rejects_bad_samples_without_changing_state(model):
    observer = MomentumObserver(model, 10.0)
    assert isinstance(observer, DisturbanceObserver)
    q, dq, tau = np.array([0.1, 0.2, 0.3]), np.array([0.5, -0.2, 0.1]), np.ones(3)
    twin = MomentumObserver(model, 10.0)
    for obs in (observer, twin):
        obs.update(q, dq, tau, 1e-3)
        obs.update(q + 1e-3 * dq, dq, tau, 1e-3)
    with pytest.raises(InvalidInputError, match="finite"):
        observer.update(q, dq, [np.nan, 0.0, 0.0], 1e-3)
    with pytest.raises(InvalidInputError, match=r"shape \(3,\)"):
        observer.update(q, dq[:2], tau, 1e-3)
    np.testing.assert_array_equal(observer.estimate, twin.estimate)
    np.testing.assert_array_equal(
        observer.update(q + 2e-3 * dq, dq, tau, 1e-3), twin.update(q + 2e-3 * dq, dq, tau, 1e-3)
    )
    observer.reset(estimate=[1.0, 2.0, 3.0])
    np.testing.assert_array_equal(observer.update(q, dq, tau, 1e-3), [1.0, 2.0, 3.0])


@pytest.mark.parametrize(
    ("gain", "message"),
    [
        (-1.0, "positive finite gain"),
        (float("nan"), "positive finite gain"),
        ("fast", "positive float"),
        (np.ones(2), r"shape \(3,\) or \(3, 3\)"),
        ([1.0, -2.0, 3.0], "positive definite"),
        (np.array([[1.0, 3.0, 0.0], [-3.0, -0.1, 0.0], [0.0, 0.0, 1.0]]), "positive definite"),
        ([1.0, np.inf, 1.0], "finite"),
    ],
)
def test_gain_validation(model, gain, message):
    with pytest.raises(GainError, match=message):
        MomentumObserver(model, gain)


def test_gain_shapes():
    np.testing.assert_array_equal(momentum_gain(2, 3.0), 3.0 * np.eye(2))
    np.testing.assert_array_equal(momentum_gain(2, [1.0, 2.0]), np.diag([1.0, 2.0]))
    assert not momentum_gain(2, 1.0).flags.writeable


def test_momentum_terms_obey_the_momentum_balance():
    # ṗ = M q̈ + Ṁ q̇ = RNEA(q, q̇, q̈) + β with Ṁ = C + Cᵀ: checked by a central difference of
    # p along q(t) = q0 + v t + a t²/2 (error O(h²) ≈ 1e-8 at h = 1e-5).
    model = panda_arm().model
    data = model.createData()
    q0, v, a = np.full(model.nv, 0.3), np.linspace(-1.0, 1.0, model.nv), np.full(model.nv, 0.7)
    h = 1e-5

    def momentum_at(t):
        return momentum_terms(model, data, q0 + v * t + 0.5 * a * t**2, v + a * t)

    rate = (momentum_at(h)[0] - momentum_at(-h)[0]) / (2.0 * h)
    _, beta = momentum_at(0.0)
    np.testing.assert_allclose(rate, pin.rnea(model, data, q0, v, a) + beta, atol=1e-6)
