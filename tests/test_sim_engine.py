"""The one closed-loop engine: any robot, observer specs, several observers, timing, noise."""

from __future__ import annotations

import dataclasses

import numpy as np
import pinocchio as pin
import pytest

from ndo_pin.errors import InvalidInputError
from ndo_pin.observers.momentum import MomentumObserver
from ndo_pin.observers.nonlinear import NonlinearDisturbanceObserver
from ndo_pin.sim.contacts import ContactForce
from ndo_pin.sim.engine import sample_count
from ndo_pin.sim.excitation import joint_ranges, multisine_within_limits, sinusoids_within_limits
from ndo_pin.sim.payload import Payload
from ndo_pin.sim.reference import MultiSineReference, TrajectoryReference
from ndo_pin.sim.scenarios import FRICTION_PAYLOAD, RIPPLE, Scenario
from ndo_pin.sim.simulate import nominal_model, simulate

SHORT = dataclasses.replace(FRICTION_PAYLOAD, duration=0.3, transient=0.0)


def test_one_sample_count_for_every_duration():
    assert sample_count(10.0, 1e-3) == 10001
    assert sample_count(0.8, 1e-3) == 801  # 0.8 / 1e-3 = 800.0000000000001
    assert sample_count(0.3, 1e-3) == 301  # 0.3 / 1e-3 = 299.99999999999994
    with pytest.raises(InvalidInputError, match="at least one period"):
        sample_count(1e-4, 1e-3)


def test_scenario_runs_on_any_robot_inside_its_joint_limits():
    result = simulate(Scenario(robot="ur5", duration=0.2), compensate=True)
    model = nominal_model("ur5")
    lower, upper = model.lowerPositionLimit, model.upperPositionLimit
    assert result.q.shape == (201, 6) and np.all(np.isfinite(result.f_hat))
    assert np.all((result.q_desired >= lower) & (result.q_desired <= upper))
    with pytest.raises(InvalidInputError, match="expected a reference for 6 joints, got one for 3"):
        simulate(dataclasses.replace(RIPPLE, robot="ur5"), duration=0.1)


def test_references_within_limits_stay_inside_and_match_their_derivatives():
    model = nominal_model("panda")
    middle, half = joint_ranges(model)
    t = np.linspace(0.0, 10.0, 10001)
    for reference in (sinusoids_within_limits(model), multisine_within_limits(model, seed=3)):
        q, dq, ddq = reference.sample(t)
        assert np.all(np.abs(q - middle) <= half + 1e-12)
        assert np.all(np.abs(dq) <= 0.5 * model.velocityLimit + 1e-12)
        # Central differences at h = 1 ms err by (h ω)²/6 ≤ 1e-4 of the peak (ω ≤ 22 rad/s).
        h = t[1] - t[0]
        fd_dq, fd_ddq = (q[2:] - q[:-2]) / (2 * h), (dq[2:] - dq[:-2]) / (2 * h)
        np.testing.assert_allclose(fd_dq, dq[1:-1], atol=1e-4 * np.abs(dq).max())
        np.testing.assert_allclose(fd_ddq, ddq[1:-1], atol=1e-4 * np.abs(ddq).max())
    frequencies = np.array(multisine_within_limits(model, harmonics=4).frequency)
    assert frequencies.shape == (model.nv, 4) and len(np.unique(frequencies)) == frequencies.size
    with pytest.raises(InvalidInputError, match=r"one shape \(nv, m\)"):
        MultiSineReference((0.0,), ((1.0,),), ((1.0, 2.0),), ((0.0,),))


def test_user_trajectory_is_checked():
    def hold(t):
        q = np.tile([0.0, 0.6, -1.4], (len(t), 1))
        return q, 0 * q, 0 * q

    result = simulate(dataclasses.replace(SHORT, reference=TrajectoryReference(hold, 3)))
    np.testing.assert_allclose(result.q_desired[-1], [0.0, 0.6, -1.4], atol=0.0)

    def short(t):
        return tuple(x[:, :2] for x in hold(t))

    with pytest.raises(InvalidInputError, match=r"of shape \(301, 3\), got shapes \[\(301, 2\)"):
        simulate(dataclasses.replace(SHORT, reference=TrajectoryReference(short, 3)))


def test_observer_as_class_instance_or_factory_gives_one_run():
    by_class = simulate(SHORT, observer=MomentumObserver)
    by_instance = simulate(SHORT, observer=MomentumObserver(nominal_model("arm3r"), SHORT.gain))
    by_factory = simulate(SHORT, observer=lambda model: MomentumObserver(model, SHORT.gain))
    for other in (by_instance, by_factory):
        np.testing.assert_array_equal(other.q, by_class.q)
        np.testing.assert_array_equal(other.f_hat, by_class.f_hat)
    assert by_class.observer == "MomentumObserver"
    with pytest.raises(InvalidInputError, match="expected an observer with model"):
        simulate(SHORT, observer=lambda model: 3.0)
    with pytest.raises(InvalidInputError, match="nv = 3, got nv = 6"):
        simulate(SHORT, observer=NonlinearDisturbanceObserver(nominal_model("ur5")))


def test_observers_share_one_sample_stream_and_one_compensates():
    both = simulate(
        SHORT, compensate=False, observers=[NonlinearDisturbanceObserver, MomentumObserver]
    )
    alone = simulate(SHORT, compensate=False, observer=MomentumObserver)
    assert list(both.estimates) == ["NonlinearDisturbanceObserver", "MomentumObserver"]
    np.testing.assert_array_equal(both.estimates["MomentumObserver"], alone.f_hat)
    chosen = simulate(
        SHORT,
        compensate="MomentumObserver",
        observers={"ndo": NonlinearDisturbanceObserver, "MomentumObserver": MomentumObserver},
    )
    compensated = simulate(SHORT, compensate=True, observer=MomentumObserver)
    np.testing.assert_array_equal(chosen.q, compensated.q)
    assert chosen.observer == "MomentumObserver" and chosen.compensated
    with pytest.raises(InvalidInputError, match="one of"):
        simulate(SHORT, compensate="kalman")
    none = simulate(SHORT, compensate=False, observers=[])
    assert np.all(np.isnan(none.f_hat)) and none.observer == ""


def test_f_dis_belongs_to_the_sample_it_is_recorded_at():
    # f_dis[k] = M(q_k) q̈ + C q̇_k + G − τ_k with the TRUE q̈ at (q_k, q̇_k, τ_k): rebuilt from
    # the record with the payload model, independently of the engine.
    result = simulate(dataclasses.replace(SHORT, friction=None), compensate=True)
    nominal = nominal_model("arm3r")
    actual = pin.Model(nominal)
    frame = actual.frames[actual.getFrameId("tip")]
    payload = FRICTION_PAYLOAD.payload
    actual.appendBodyToJoint(
        frame.parentJoint,
        pin.Inertia(payload.mass, np.zeros(3), np.diag(payload.inertia)),
        frame.placement,
    )
    data, ndata = actual.createData(), nominal.createData()
    for k in (0, 1, 150, 300):
        q, dq, tau = result.q[k], result.dq[k], result.tau[k]
        ddq = pin.aba(actual, data, q, dq, tau)
        expected = pin.rnea(nominal, ndata, q, dq, ddq) - tau
        np.testing.assert_allclose(result.f_dis[k], expected, atol=1e-9)


def test_contact_part_is_recorded_and_payload_can_arrive_mid_run():
    wrench = (0.0, 5.0, -10.0, 0.0, 0.0, 0.0)
    scenario = dataclasses.replace(
        SHORT,
        friction=None,
        payload=Payload(mass=1.0, attach_time=0.2),
        contacts=(ContactForce("tip", wrench, start=0.1),),
    )
    result = simulate(scenario, compensate=False)
    before, contact_only, loaded = slice(0, 100), slice(100, 200), slice(200, None)
    np.testing.assert_allclose(result.f_ext[before], 0.0, atol=0.0)
    np.testing.assert_allclose(result.f_dis[before], 0.0, atol=1e-9)
    # Exact model and no payload yet: the whole disturbance is the contact's.
    np.testing.assert_allclose(result.f_dis[contact_only], result.f_ext[contact_only], atol=1e-9)
    assert np.abs(result.f_ext[contact_only]).max() > 1.0
    gap = np.abs(result.f_dis[loaded] - result.f_ext[loaded]).min(axis=0)
    assert gap[1] > 1.0  # the 1 kg payload loads joint 2 from 0.2 s on


def test_velocity_noise_is_seeded_and_reaches_the_controller():
    noisy = dataclasses.replace(SHORT, velocity_noise=0.01, seed=4)
    a, b = simulate(noisy), simulate(noisy)
    c = simulate(dataclasses.replace(noisy, seed=5))
    np.testing.assert_array_equal(a.q, b.q)
    assert np.abs(a.q - c.q).max() > 0.0
    noise = a.dq_measured - a.dq
    assert 0.008 < noise.std() < 0.012  # σ = 0.01 over 903 draws: ±3 % standard error
    np.testing.assert_array_equal(simulate(SHORT).dq_measured, simulate(SHORT).dq)
    with pytest.raises(InvalidInputError, match="velocity_noise >= 0"):
        dataclasses.replace(SHORT, velocity_noise=-1.0)


def test_per_joint_gains_act_per_joint():
    stiff = simulate(dataclasses.replace(SHORT, kp=(25.0, 400.0, 25.0), kd=(10.0, 40.0, 10.0)))
    plain = simulate(SHORT, compensate=True)
    error = np.abs(stiff.tracking_error).max(axis=0) / np.abs(plain.tracking_error).max(axis=0)
    assert error[1] < 0.5 < error[0] and 0.5 < error[2]


def test_unchecked_update_is_update_without_the_checks():
    model = nominal_model("arm3r")
    rng = np.random.default_rng(0)
    checked, lean = (MomentumObserver(model, 45.0) for _ in range(2))
    q, dq = rng.normal(size=3), rng.normal(size=3)
    for observer in (checked, lean):
        observer.reset(q, dq)
    for _ in range(50):
        q, dq, tau = q + 1e-3 * dq, dq + 1e-2 * rng.normal(size=3), rng.normal(size=3)
        np.testing.assert_array_equal(
            lean.update_unchecked(q, dq, tau, 1e-3), checked.update(q, dq, tau, 1e-3)
        )
    before = lean.estimate
    with pytest.raises(InvalidInputError, match="finite values in tau"):
        lean.update_unchecked(q, dq, np.array([np.nan, 0.0, 0.0]), 1e-3)
    np.testing.assert_array_equal(lean.estimate, before)


def test_mujoco_plant_agrees_loosely_with_the_rk4_plant():
    pytest.importorskip("mujoco")
    from ndo_pin.sim.metrics import run_metrics

    runs = {}
    for plant in ("pinocchio", "mujoco"):
        scenario = dataclasses.replace(FRICTION_PAYLOAD, plant=plant, duration=2.0)
        runs[plant] = simulate(scenario, compensate=True)
    a, b = (run_metrics(runs[p], 1.0) for p in ("pinocchio", "mujoco"))
    # Implicit Euler with ideal Coulomb friction against RK4 with tanh friction: measured
    # 0.2–9 % apart in tracking (joint 1's 0.4 mrad error the most), 0.2–1 % in the
    # disturbance, 0.6 mrad in q.
    np.testing.assert_allclose(b.tracking_rmse_rad, a.tracking_rmse_rad, rtol=0.15)
    np.testing.assert_allclose(b.disturbance_rms, a.disturbance_rms, rtol=0.05)
    np.testing.assert_allclose(runs["mujoco"].q, runs["pinocchio"].q, atol=5e-3)
    with pytest.raises(InvalidInputError, match="expected robot 'arm3r' for plant='mujoco'"):
        simulate(Scenario(robot="ur5", plant="mujoco", duration=0.1))


def test_mujoco_plant_records_the_contact_torque_at_each_sample():
    pytest.importorskip("mujoco")
    wrenches = [(5.0, -3.0, 8.0, 0.0, 0.2, 0.0), (0.0, 2.0, 0.0, 0.0, 0.0, 0.1)]
    contacts = (
        ContactForce("tip", wrenches[0], start=0.1, end=0.3),
        ContactForce("tip", wrenches[1], start=0.2),
    )
    scenario = dataclasses.replace(RIPPLE, plant="mujoco", duration=0.5, contacts=contacts)
    result = simulate(scenario, compensate=False)
    model = nominal_model("arm3r")
    data, tip = model.createData(), model.getFrameId("tip")
    for k in (50, 150, 250, 400):  # none, the first, both, the second
        t = result.time[k]
        jacobian = pin.computeFrameJacobian(model, data, result.q[k], tip, pin.LOCAL_WORLD_ALIGNED)
        active = [w for w, c in zip(wrenches, contacts, strict=True) if c.active(t)]
        expected = sum((jacobian.T @ np.array(w) for w in active), np.zeros(3))
        np.testing.assert_allclose(result.f_ext[k], expected, rtol=1e-12, atol=1e-12)
    assert np.abs(result.f_ext[250]).max() > 1.0
