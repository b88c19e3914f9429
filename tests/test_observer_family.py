"""The sliding-mode, Kalman and filtered-dynamics observers: closed-form step responses on a
still arm, convergence on a moving Panda, the discretization bound, batch = loop, compiled =
NumPy, refusals with their messages, and the names the command line and studies use."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from scipy.linalg import solve_discrete_are

import ndo_pin
from ndo_pin.comparison.arms import panda_arm
from ndo_pin.comparison.motion import SinusoidalMotion
from ndo_pin.errors import GainError, InvalidInputError
from ndo_pin.estimation import estimate_chunks
from ndo_pin.estimation.batch import _fast_path
from ndo_pin.observers.kalman_gain import steady_covariance
from ndo_pin.observers.registry import FAMILY, family_observer
from ndo_pin.study.spec import ObserverChoice

F = np.array([3.0, -5.0, 2.0, 4.0, -1.0, 1.5, -0.8])  # the step [N·m]
FAMILY_CLASSES = {
    "smo": ndo_pin.SlidingModeObserver,
    "kalman": ndo_pin.KalmanDisturbanceObserver,
    "kalman-steady": lambda m, **kw: ndo_pin.KalmanDisturbanceObserver(m, steady=True, **kw),
    "fdo": ndo_pin.FilteredDynamicsObserver,
}


@pytest.fixture(scope="module")
def panda():
    return panda_arm().model


@pytest.fixture(scope="module")
def still(panda):
    """A pose held still while τ = G − F: f_dis = G − τ = F, and f̄ = F every interval."""
    q = pin.neutral(panda) + 0.3
    gravity = pin.computeGeneralizedGravity(panda, panda.createData(), q)
    return q, np.zeros(panda.nv), gravity - F


def step_response(observer, still, dt, duration):
    q, dq, tau = still
    observer.reset(q, dq)
    n = round(duration / dt)
    return np.arange(1, n + 1) * dt, np.array([observer.update(q, dq, tau, dt) for _ in range(n)])


def test_fdo_is_tustins_pole_exactly_and_the_continuous_lag_to_third_order(panda, still):
    omega, dt = 45.0, 1e-3
    t, f_hat = step_response(ndo_pin.FilteredDynamicsObserver(panda, omega), still, dt, 0.3)
    pole = (2.0 - omega * dt) / (2.0 + omega * dt)
    exact = F * (1.0 - pole ** np.arange(1, len(t) + 1))[:, None]
    np.testing.assert_allclose(f_hat, exact, rtol=0, atol=1e-12)
    # against 1 − exp(−ω t): the Padé pole's error (ω dt)³/12 per step, 3.1e-4 N·m measured
    continuous = F * (1.0 - np.exp(-omega * t))[:, None]
    np.testing.assert_allclose(f_hat, continuous, rtol=0, atol=4e-4)


def test_smo_linear_part_is_critically_damped_at_omega_with_first_order_error(panda, still):
    omega = 45.0
    errors = []
    for dt in (1e-3, 5e-4, 2.5e-4):
        observer = ndo_pin.SlidingModeObserver(panda, omega, rate=0.0)
        t, f_hat = step_response(observer, still, dt, 0.3)
        exact = F * (1.0 - (1.0 + omega * t) * np.exp(-omega * t))[:, None]
        errors.append(np.abs(f_hat - exact).max() / np.abs(F).max())
    # measured 1.41 %, 0.70 %, 0.35 %: symplectic Euler is first order in ω dt
    assert errors[0] < 0.015 and errors[2] < 0.004, errors
    np.testing.assert_allclose(errors[0] / errors[1], 2.0, rtol=0.05)
    np.testing.assert_allclose(errors[1] / errors[2], 2.0, rtol=0.05)


def test_smo_with_switching_terms_settles_to_the_step_within_one_switching_step(panda, still):
    observer = ndo_pin.SlidingModeObserver(panda)
    gains = observer.gains
    np.testing.assert_allclose(gains["T2"], 90.0)
    np.testing.assert_allclose(gains["S2"], 2025.0)
    np.testing.assert_allclose(gains["S1"], 11.0)
    np.testing.assert_allclose(gains["T1"], 1.5 * np.sqrt(10.0))
    dt = 1e-3
    t, f_hat = step_response(observer, still, dt, 0.3)
    # after 0.15 s (6.75/ω) only chattering is left, about one S₁ dt = 0.011 N·m (measured
    # 0.0119 N·m at 1 ms, 0.0066 at 0.5 ms)
    np.testing.assert_allclose(f_hat[t >= 0.15], np.broadcast_to(F, f_hat[t >= 0.15].shape),
                               rtol=0, atol=1.5 * 11.0 * dt)  # fmt: skip


def test_kalman_steady_state_is_scipys_dare_and_the_continuous_filter(panda, still):
    dt, rate, variance = 1e-3, np.array([10.0, 1e3, 0.01]), np.array([1e-6, 1e-8, 1e-4])
    a, b, c = steady_covariance(dt, rate, variance)
    for i in range(3):
        transition = np.array([[1.0, dt], [0.0, 1.0]])
        dare = solve_discrete_are(
            transition.T, np.array([[1.0], [0.0]]), np.diag([0.0, (rate[i] * dt) ** 2]),
            np.array([[variance[i]]]),
        )  # fmt: skip
        np.testing.assert_allclose([a[i], b[i], c[i]], dare[[0, 0, 1], [0, 1, 1]], rtol=1e-9)
    q = still[0]
    mass = pin.crba(panda, panda.createData(), q)
    omega = np.sqrt(10.0 / (1e-3 * np.sqrt((mass * mass).sum(axis=1))))  # √(r/σ_p)
    errors = []
    for dt in (1e-3, 5e-4, 2.5e-4):
        observer = ndo_pin.KalmanDisturbanceObserver(panda, design_dt=dt, steady=True, q_ref=q)
        t, f_hat = step_response(observer, still, dt, 0.3)
        phase = omega * t[:, None] / np.sqrt(2.0)
        exact = F * (1.0 - np.exp(-phase) * (np.cos(phase) + np.sin(phase)))
        errors.append(np.abs(f_hat - exact).max() / np.abs(F).max())
        # time-varying from the same steady state at the same pose: the same filter
        varying = ndo_pin.KalmanDisturbanceObserver(panda, design_dt=dt, q_ref=q)
        np.testing.assert_allclose(step_response(varying, still, dt, 0.3)[1], f_hat, atol=1e-12)
    # measured 2.55 %, 1.38 %, 0.75 % (the wrist's ω = 867 rad/s dominates): first order
    assert errors[2] < 0.01, errors
    assert 1.7 < errors[0] / errors[1] < 2.1 and 1.7 < errors[1] / errors[2] < 2.1, errors


@pytest.mark.parametrize("name", list(FAMILY_CLASSES))
def test_converges_on_a_moving_panda_to_a_step_within_3_percent(name, panda):
    motion = SinusoidalMotion(panda, [0.1, 0.3, -0.2, -1.8, 0.1, 1.6, 0.5],
                              [0.4, 0.3, 0.4, 0.3, 0.5, 0.4, 0.6],
                              [1.1, 1.7, 2.3, 1.3, 2.9, 1.9, 3.1])  # fmt: skip
    t_step, dt = 0.2, 1e-3

    def disturbance(t):
        return F * (t >= t_step)

    observer = FAMILY_CLASSES[name](panda)
    q, dq, _ = motion.state(0.0)
    observer.reset(q, dq)
    late = []
    for k in range(1000):
        q, dq, _ = motion.state((k + 1) * dt)
        f_hat = observer.update(q, dq, motion.held_torque(k * dt, dt, disturbance), dt)
        if (k + 1) * dt >= 0.7:  # 0.5 s after the step
            late.append(f_hat)
    error = np.abs(np.array(late) - F).max(axis=0) / np.abs(F)
    assert np.all(error < 0.03), (name, error)  # measured below 1 % on every joint


def test_smo_is_stable_below_its_bound_and_diverges_past_it(panda, still):
    observer = ndo_pin.SlidingModeObserver(panda)
    bound = observer.max_stable_dt()
    np.testing.assert_allclose(bound, 2.0 * (np.sqrt(2.0) - 1.0) / 45.0, rtol=1e-12)
    linear = ndo_pin.SlidingModeObserver(panda, rate=0.0)  # the bound is the linear part's
    _, inside = step_response(linear, still, 0.9 * bound, 400 * bound)
    assert np.abs(inside[-1] - F).max() < 1e-9 * np.abs(F).max()
    # with the switching terms it stays bounded there, chattering by about T₁, S₁ × dt
    # (2.2 N·m measured at dt = 0.017 s): a reason to stay far below the bound
    _, inside = step_response(ndo_pin.SlidingModeObserver(panda), still, 0.9 * bound, 400 * bound)
    assert np.abs(inside[-50:] - F).max() < 3.0
    _, outside = step_response(ndo_pin.SlidingModeObserver(panda), still, 1.1 * bound, 400 * bound)
    assert np.abs(outside[-1]).max() > 1e6


def test_fdo_and_kalman_have_no_bound(panda, still):
    # Tustin's pole is in (−1, 1) for every ω dt: at ω dt = 9 it alternates and converges
    _, f_hat = step_response(ndo_pin.FilteredDynamicsObserver(panda, 45.0), still, 0.2, 20.0)
    assert np.sign(f_hat[1, 0] - F[0]) != np.sign(f_hat[2, 0] - F[0])
    np.testing.assert_allclose(f_hat[-1], F, rtol=1e-9)
    _, f_hat = step_response(ndo_pin.KalmanDisturbanceObserver(panda), still, 0.2, 20.0)
    np.testing.assert_allclose(f_hat[-1], F, rtol=1e-9)


@pytest.mark.parametrize("name", list(FAMILY_CLASSES))
def test_batch_equals_the_loop_and_compiled_equals_numpy(name, panda):
    from ndo_pin.logs import model_joint_names

    rng = np.random.default_rng(3)
    n = 400
    t = np.cumsum(rng.uniform(0.8e-3, 1.2e-3, n))
    q = 0.3 + np.cumsum(rng.normal(size=(n, 7)) * 1e-3, axis=0)
    dq = np.cumsum(rng.normal(size=(n, 7)) * 1e-2, axis=0)
    tau = rng.normal(size=(n, 7)) * 5.0
    log = ndo_pin.JointLog.from_arrays(t, q, tau, dq=dq, joint_names=model_joint_names(panda))
    friction = ndo_pin.JointFriction([2.0] * 7, [0.5] * 7, [0.1] * 7, velocity_scale=0.05)
    for kwargs in ({}, {"friction": friction}):
        make = FAMILY_CLASSES[name]
        observer = make(panda, **kwargs) if kwargs else make(panda)
        observer.reset(q[0], dq[0])
        loop = [observer.estimate] + [
            observer.update(q[k], dq[k], tau[k - 1], t[k] - t[k - 1]) for k in range(1, n)
        ]
        fresh = make(panda, **kwargs) if kwargs else make(panda)
        assert _fast_path(fresh) is not None  # the batched path, not the loop again
        batch = ndo_pin.estimate(fresh, log)
        np.testing.assert_allclose(batch.f_hat, np.array(loop), rtol=0, atol=1e-9)
        compiled = make(panda, **kwargs) if kwargs else make(panda)
        assert compiled.compile()
        fast = ndo_pin.estimate(compiled, log)
        np.testing.assert_allclose(fast.f_hat, np.array(loop), rtol=0, atol=1e-10)
        assert np.abs(batch.f_hat).max() > 1.0
        pieces = [log.rows(0, 150), log.rows(150, n)]
        observer = make(panda, **kwargs) if kwargs else make(panda)
        chunks = estimate_chunks(observer, pieces)
        np.testing.assert_allclose(np.vstack([c.f_hat for c in chunks]), batch.f_hat, atol=1e-9)


def test_live_estimator_takes_them_and_estimate_repeats_it(panda):
    from ndo_pin.live import LiveEstimator

    rng = np.random.default_rng(1)
    t = np.cumsum(rng.uniform(0.8e-3, 1.2e-3, 200))
    q = np.cumsum(rng.normal(size=(200, 7)) * 1e-3, axis=0)
    dq = np.cumsum(rng.normal(size=(200, 7)) * 1e-2, axis=0)
    tau = rng.normal(size=(200, 7)) * 5.0
    for make in FAMILY_CLASSES.values():
        estimator = LiveEstimator(make(panda), capacity=300)  # it calls compile()
        for k in range(200):
            estimator.step(t[k], q[k], dq[k], tau[k])
        result = estimator.finish()
        offline = ndo_pin.estimate(make(panda), result.log)
        np.testing.assert_allclose(offline.f_hat, result.estimate.f_hat, rtol=0, atol=1e-10)
        assert offline.settings == result.estimate.settings


@pytest.mark.parametrize("name", list(FAMILY_CLASSES))
def test_bad_samples_are_refused_and_the_state_is_untouched(name, panda, still):
    observer = FAMILY_CLASSES[name](panda)
    q, dq, tau = still
    step_response(observer, still, 1e-3, 0.02)
    before = {k: getattr(observer, k) for k in ("estimate", "momentum_error", "covariance")
              if hasattr(observer, k)}  # fmt: skip
    bad = dq.copy()
    bad[3] = np.nan
    with pytest.raises(
        InvalidInputError, match=r"expected finite values in dq, got nan at index 3"
    ):
        observer.update(q, bad, tau, 1e-3)
    with pytest.raises(InvalidInputError, match=r"expected tau of shape \(7,\), got shape \(6,\)"):
        observer.update(q, dq, tau[:6], 1e-3)
    with pytest.raises(InvalidInputError, match=r"expected a finite dt > 0 \[s\], got -0.001"):
        observer.update(q, dq, tau, -1e-3)
    for key, value in before.items():
        np.testing.assert_array_equal(getattr(observer, key), value)
    np.testing.assert_array_equal(observer.update(q, dq, tau, 1e-3), step_response(
        FAMILY_CLASSES[name](panda), still, 1e-3, 0.021)[1][-1])  # fmt: skip


def test_a_diverged_smo_sample_is_refused_with_the_state_kept(panda, still):
    observer = ndo_pin.SlidingModeObserver(panda, 45.0)
    q, dq, tau = still
    observer.reset(q, dq)
    observer.update(q, dq, tau, 1e-3)
    kept = observer.estimate, observer.momentum_error
    with np.errstate(over="ignore"), pytest.raises(InvalidInputError, match="became non-finite"):
        observer.update(q, dq, np.full(7, 1e308), 1e-3)
    np.testing.assert_array_equal(observer.estimate, kept[0])
    np.testing.assert_array_equal(observer.momentum_error, kept[1])


def test_bad_gains_are_refused_with_messages(panda):
    with pytest.raises(GainError, match=r"expected bandwidth > 0 \[rad/s\].*got -1.0 at joint 0"):
        ndo_pin.SlidingModeObserver(panda, -1.0)
    with pytest.raises(GainError, match=r"expected rate >= 0 \[N·m/s\].*got -2.0 at joint 3"):
        ndo_pin.SlidingModeObserver(panda, rate=[1, 1, 1, -2, 1, 1, 1])
    with pytest.raises(GainError, match=r"expected bandwidth as a number or shape \(7,\), got"):
        ndo_pin.FilteredDynamicsObserver(panda, [1.0, 2.0])
    with pytest.raises(GainError, match=r"expected velocity_noise as a number \[rad/s\]"):
        ndo_pin.KalmanDisturbanceObserver(panda, velocity_noise="low")
    with pytest.raises(GainError, match=r"expected rate > 0 \[N·m/s\]"):
        ndo_pin.KalmanDisturbanceObserver(panda, rate=0.0)
    with pytest.raises(GainError, match=r"expected a positive finite design_dt"):
        ndo_pin.KalmanDisturbanceObserver(panda, design_dt=float("nan"))
    with pytest.raises(GainError, match=r"steady state is finite and positive, got σ_v = \[1e-300"):
        ndo_pin.KalmanDisturbanceObserver(panda, velocity_noise=1e-300)
    with pytest.raises(InvalidInputError, match=r"expected steady as True or False, got 'yes'"):
        ndo_pin.KalmanDisturbanceObserver(panda, steady="yes")
    with pytest.raises(InvalidInputError, match=r"expected a finite momentum_error of shape"):
        ndo_pin.SlidingModeObserver(panda).reset(momentum_error=[0.0])


def test_kalman_exposes_its_uncertainty(panda, still):
    observer = ndo_pin.KalmanDisturbanceObserver(panda, q_ref=still[0])
    covariance = observer.covariance
    assert covariance.shape == (7, 2, 2)
    np.testing.assert_allclose(covariance, np.swapaxes(covariance, 1, 2))
    assert np.all(np.linalg.eigvalsh(covariance) > 0.0)
    np.testing.assert_allclose(observer.uncertainty, np.sqrt(covariance[:, 1, 1]))
    step_response(observer, still, 1e-3, 0.05)  # at the same pose and dt it stays put
    np.testing.assert_allclose(observer.covariance, covariance, rtol=1e-9)
    # a faster expected change trusts the estimate less
    faster = ndo_pin.KalmanDisturbanceObserver(panda, rate=100.0, q_ref=still[0])
    assert np.all(faster.uncertainty > observer.uncertainty)


def test_estimates_record_settings_and_lag(panda):
    from ndo_pin.logs import model_joint_names

    t = np.arange(5) * 1e-3
    q, zero = 0.3 + np.arange(35).reshape(5, 7) * 1e-3, np.zeros((5, 7))  # no repeated rows
    log = ndo_pin.JointLog.from_arrays(t, q, zero, dq=zero, joint_names=model_joint_names(panda))
    smo = ndo_pin.estimate(ndo_pin.SlidingModeObserver(panda, 40.0), log)
    np.testing.assert_allclose(smo.lag, 2.0 / 40.0)  # ω²/(s + ω)² lags by 2/ω
    assert smo.settings["rate"] == [10.0] * 7
    fdo = ndo_pin.estimate(ndo_pin.FilteredDynamicsObserver(panda, 50.0), log)
    np.testing.assert_allclose(fdo.lag, 1.0 / 50.0)
    kalman = ndo_pin.estimate(ndo_pin.KalmanDisturbanceObserver(panda, steady=True), log)
    assert kalman.lag == 0.0 and kalman.settings["steady"] is True
    assert kalman.settings["design_dt"] == 1e-3 and kalman.settings["velocity_noise"] == [1e-3] * 7


def test_the_registry_cli_and_study_names(panda):
    from ndo_pin.cli import estimate as estimate_cli
    from ndo_pin.cli import live as live_cli

    for kind, (cls, keyword, default, _) in FAMILY.items():
        observer = family_observer(kind, panda)
        assert type(observer) is cls
        assert estimate_cli.OBSERVERS[kind] == default == live_cli.OBSERVERS[kind]
        built = ObserverChoice(kind, kind, 2.0 * default).build(panda)
        np.testing.assert_allclose(getattr(built, keyword), 2.0 * default)
    import argparse

    for cli in (estimate_cli, live_cli):
        parser = argparse.ArgumentParser()
        cli.add_arguments(parser)
        extra = ["--sim"] if cli is live_cli else ["log.csv", "--robot", "arm3r"]
        for kind in FAMILY:
            args = parser.parse_args([*extra, "--observer", kind, "--out", "x"])
            assert args.observer == kind
    assert {"SlidingModeObserver", "KalmanDisturbanceObserver", "FilteredDynamicsObserver"} <= set(
        ndo_pin.__all__
    )


@pytest.mark.parametrize(
    ("kind", "printed"),
    [
        ("smo", "SlidingModeObserver, ω = 30"),
        ("kalman", "KalmanDisturbanceObserver, r = 30"),
        ("fdo", "FilteredDynamicsObserver, ω = 30"),
    ],
)
def test_estimate_command_runs_each_and_writes_the_loops_numbers(kind, printed, tmp_path, capsys):
    import ndo_pin.sim as sim
    from ndo_pin.cli import main
    from ndo_pin.logs import read_log, record

    model = ndo_pin.load_model("arm3r")
    log = record(sim.simulate(sim.FRICTION_PAYLOAD, duration=0.3), model, rate=500.0)
    log.write_csv(tmp_path / "arm.csv")
    args = ["estimate", str(tmp_path / "arm.csv"), "--robot", "arm3r", "--no-page"]
    assert main([*args, "--observer", kind, "--gain", "30", "--out", str(tmp_path / "o")]) == 0
    assert f"{printed}, no friction model" in capsys.readouterr().out
    rows = np.loadtxt(tmp_path / "o" / "estimate.csv", delimiter=",", skiprows=2)
    expected = ndo_pin.estimate(family_observer(kind, model, 30.0), read_log(tmp_path / "arm.csv"))
    np.testing.assert_allclose(rows[:, 1:], expected.f_hat, rtol=0, atol=1e-6)  # CSV digits


@pytest.mark.parametrize("robot", ["arm3r", "ur5"])
def test_the_defaults_work_on_the_bundled_arm_and_the_ur5(robot):
    model = ndo_pin.load_model(robot)
    rng = np.random.default_rng(0)
    n = model.nv
    motion = SinusoidalMotion(
        model, rng.uniform(-1, 1, n), rng.uniform(0.2, 0.4, n), rng.uniform(1, 3, n)
    )
    step = np.linspace(3.0, -2.0, n) + 0.5

    def disturbance(t):
        return step * (t >= 0.2)

    for cls in (
        ndo_pin.SlidingModeObserver,
        ndo_pin.KalmanDisturbanceObserver,
        ndo_pin.FilteredDynamicsObserver,
    ):
        observer = cls(model)
        q, dq, _ = motion.state(0.0)
        observer.reset(q, dq)
        late = []
        for k in range(1000):
            q, dq, _ = motion.state((k + 1) * 1e-3)
            f_hat = observer.update(q, dq, motion.held_torque(k * 1e-3, 1e-3, disturbance), 1e-3)
            if (k + 1) * 1e-3 >= 0.7:
                late.append(f_hat)
        error = np.abs(np.array(late) - step).max(axis=0) / np.abs(step)
        assert np.all(error < 0.03), (robot, cls.__name__, error)  # SMO 0.6 % and 1.7 %
