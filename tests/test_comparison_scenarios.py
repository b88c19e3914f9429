"""Comparison scenarios: every observer finds J_fᵀ w after a step wrench; seeded noise."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from ndo_pin.comparison import scenarios
from ndo_pin.comparison.arms import Arm, arm3r, panda_arm
from ndo_pin.comparison.motion import SinusoidalMotion
from ndo_pin.comparison.study import STEP_WRENCHES, observers_for
from ndo_pin.errors import InvalidInputError
from ndo_pin.observers.momentum import MomentumObserver


@pytest.fixture(scope="module")
def arms():
    return {"arm3r": arm3r(), "panda": panda_arm()}


@pytest.mark.parametrize("which", ["arm3r", "panda"])
def test_step_wrench_every_observer_converges_to_jacobian_transpose_wrench(arms, which):
    arm = arms[which]
    wrench = np.array(STEP_WRENCHES[arm.name])
    run = scenarios.step_wrench(arm, wrench, observers_for(arm.name), 0.1, 0.8)
    model = arm.model
    jac = pin.computeFrameJacobian(
        model, model.createData(), run.q[-1], model.getFrameId(arm.frame), pin.LOCAL_WORLD_ALIGNED
    )
    truth = jac.T @ wrench
    # Same nominal and actual model: the recorded f_dis is the wrench's torque, exactly.
    np.testing.assert_allclose(run.f_dis[-1], truth, atol=1e-9)
    np.testing.assert_allclose(run.f_dis[: round(0.1 / run.dt)], 0.0, atol=1e-9)  # before it
    for label, estimate in run.estimates.items():
        # 0.7 s after the step; the slowest (NDO c = 50 on the 3R arm) is at 0.08 %.
        np.testing.assert_allclose(
            estimate[-1], truth, atol=2e-3 * np.linalg.norm(truth), err_msg=label
        )


def test_noise_is_seeded_and_reproducible(arms):
    arm = arms["arm3r"]
    wrench = np.array(STEP_WRENCHES[arm.name])
    chosen = {"momentum": lambda m: MomentumObserver(m, 45.0)}

    def noisy(seed):
        return scenarios.step_wrench(arm, wrench, chosen, 0.05, 0.1, 0.01, seed)

    first, again, other = noisy(4), noisy(4), noisy(5)
    np.testing.assert_array_equal(first.estimates["momentum"], again.estimates["momentum"])
    np.testing.assert_array_equal(first.q, again.q)
    assert np.abs(first.estimates["momentum"] - other.estimates["momentum"]).max() > 0.1
    assert first.velocity_noise == 0.01 and first.event == 0.05


def test_paper_case_records_the_papers_disturbance(arms):
    chosen = {"momentum": lambda m: MomentumObserver(m, 45.0)}
    run = scenarios.paper_case("friction_payload", arms["arm3r"].model, chosen, duration=0.2)
    assert run.time.shape == (201,) and run.q.shape == (201, 3)
    assert np.abs(run.f_dis).max() > 5.0  # a 1 kg payload on a 1 m arm, and friction
    with pytest.raises(InvalidInputError, match=r"expected a case in \['friction_payload', "):
        scenarios.paper_case("wind", arms["arm3r"].model, chosen)


def test_inputs_are_checked(arms):
    arm, chosen = arms["arm3r"], {}
    with pytest.raises(InvalidInputError, match=r"expected a finite wrench of shape \(6,\)"):
        scenarios.step_wrench(arm, np.zeros(3), chosen)
    with pytest.raises(InvalidInputError, match=r"expected an arm in \['arm3r', 'panda"):
        scenarios.step_wrench(Arm(arm.model, "tip", "ur5"), np.zeros(6), chosen)
    with pytest.raises(InvalidInputError, match=r"expected 0 <= t_step < duration, got 0.5, 0.2"):
        scenarios.step_wrench(arm, np.zeros(6), chosen, t_step=0.5, duration=0.2)
    with pytest.raises(InvalidInputError, match=r"expected velocity_noise >= 0"):
        scenarios.step_wrench(arm, np.zeros(6), chosen, velocity_noise=-1.0)


def test_prescribed_motion_gives_exact_samples(arms):
    # Oracle free of simulation error: with the interval-averaged torque, the momentum
    # balance holds up to the trapezoidal rule, so f̂ settles on the constant disturbance.
    model = arms["arm3r"].model
    motion = SinusoidalMotion(model, [0.2, 0.4, -0.6], [0.3, 0.2, 0.4], [1.0, 1.5, 2.0])
    force = np.array([1.0, -2.0, 0.5])
    observer, dt = MomentumObserver(model, 45.0), 1e-3
    observer.reset(*motion.state(0.0)[:2])
    for k in range(500):
        q, dq, _ = motion.state((k + 1) * dt)
        estimate = observer.update(q, dq, motion.held_torque(k * dt, dt, lambda t: force), dt)
    np.testing.assert_allclose(estimate, force, atol=1e-3)
    with pytest.raises(InvalidInputError, match=r"expected amplitude as 3 finite numbers"):
        SinusoidalMotion(model, np.zeros(3), [1.0, np.nan, 0.0], np.ones(3))


@pytest.mark.parametrize("sigma", [-1.0, float("inf"), float("nan")])
def test_velocity_noise_is_checked_by_the_scenario(arms, sigma):
    arm = arms["arm3r"]
    with pytest.raises(InvalidInputError, match=r"expected velocity_noise >= 0 \[rad/s\]"):
        scenarios.paper_case("ripple", arm.model, {}, 0.1, velocity_noise=sigma)
    with pytest.raises(InvalidInputError, match=r"expected velocity_noise >= 0 \[rad/s\]"):
        scenarios.step_wrench(arm, np.zeros(6), {}, velocity_noise=sigma)
