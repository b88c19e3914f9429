"""The simulator's control laws: computed torque and joint impedance (ndo_pin.sim.controller)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from _robots import panda

import ndo_pin
from ndo_pin.errors import GainError, InvalidInputError
from ndo_pin.sim import ContactForce, MultiSineReference, Scenario, simulate
from ndo_pin.sim.controller import ComputedTorqueController, JointImpedanceController

POSE = np.array([0.0, -0.3, 0.0, -1.9, 0.0, 1.7, 0.8])


def _law(controller, q_des, dq_des):
    return controller.tracking(q_des[None], dq_des[None], np.zeros((1, len(q_des))))


def test_the_impedance_law_is_k_e_plus_d_e_dot_on_top_of_rnea():
    model = panda()
    data = model.createData()
    rng = np.random.default_rng(0)
    K, D = rng.uniform(50, 200, model.nv), rng.uniform(5, 20, model.nv)
    q_des, dq_des = POSE, rng.normal(size=model.nv)
    law = _law(JointImpedanceController(model, K, D), q_des, dq_des)
    for _ in range(5):
        q, dq = POSE + 0.1 * rng.normal(size=model.nv), rng.normal(size=model.nv)
        expected = pin.rnea(model, data, q, dq, np.zeros(model.nv))
        expected += K * (q_des - q) + D * (dq_des - dq)
        np.testing.assert_allclose(law(0, q, dq), expected, rtol=0, atol=1e-12)
    # at rest on the reference: gravity alone, as Pinocchio computes it
    np.testing.assert_allclose(
        _law(JointImpedanceController(model, 100.0, 10.0), POSE, np.zeros(model.nv))(
            0, POSE, np.zeros(model.nv)
        ),
        pin.computeGeneralizedGravity(model, data, POSE),
        rtol=0,
        atol=1e-12,
    )


def test_a_computed_torque_hold_asks_other_joints_for_m_j1_and_an_impedance_for_nothing():
    # why a residual of a touched arm depends on the hold (docs/identification.md §6)
    model = panda()
    data = model.createData()
    M = pin.crba(model, data, POSE)
    M = np.triu(M) + np.triu(M, 1).T
    gravity = pin.computeGeneralizedGravity(model, data, POSE)
    delta = np.zeros(model.nv)
    delta[0] = 1e-3  # joint 1 deflected by 1 mrad, at rest
    q_des, zero = POSE + delta, np.zeros(model.nv)
    computed = _law(ComputedTorqueController(model, 100.0, 20.0), q_des, zero)(0, POSE, zero)
    np.testing.assert_allclose(computed - gravity, 100.0 * 1e-3 * M[:, 0], rtol=1e-10)
    # joint 3 is asked for more than joint 1 here: docs/identification.md §6 quotes 1.15
    np.testing.assert_allclose(M[2, 0] / M[0, 0], 1.15, atol=0.005)
    impedance = _law(JointImpedanceController(model, 100.0, 20.0), q_des, zero)(0, POSE, zero)
    np.testing.assert_allclose(impedance - gravity, 100.0 * delta, rtol=0, atol=1e-12)


def test_an_impedance_hold_yields_to_a_constant_push_by_its_stiffness():
    # closed form: at rest, K (q_d − q) + J(q)ᵀ F = 0 on the exact model (gravity compensated)
    model = ndo_pin.load_model("arm3r")
    q0 = np.array([0.3, 0.5, -0.4])
    still = MultiSineReference(
        offset=tuple(q0), amplitude=((0.0,),) * 3, frequency=((1.0,),) * 3, phase=((0.0,),) * 3
    )
    K = np.array([80.0, 120.0, 60.0])
    force = (0.0, 0.0, -5.0, 0.0, 0.0, 0.0)
    scenario = Scenario(
        robot=model,
        reference=still,
        contacts=(ContactForce("tip", force, 0.5, 100.0),),
        duration=6.0,
        transient=0.0,
    )
    run = simulate(
        scenario,
        compensate=False,
        observers=[],
        controller=JointImpedanceController(model, K, 20.0),
    )
    q = run.q[-1]
    data = model.createData()
    J = pin.computeFrameJacobian(model, data, q, model.getFrameId("tip"), pin.LOCAL_WORLD_ALIGNED)
    np.testing.assert_allclose(K * (q - q0), J.T @ np.array(force), rtol=1e-4, atol=1e-6)
    assert np.abs(run.dq[-1]).max() < 1e-4


def test_bad_controllers_are_refused_with_what_was_expected():
    model = panda()
    with pytest.raises(GainError, match="expected a positive finite stiffness, got -1.0"):
        JointImpedanceController(model, -1.0, 1.0)
    with pytest.raises(GainError, match="expected damping as a positive number or 7 of them"):
        JointImpedanceController(model, 1.0, [1.0, 2.0])
    scenario = Scenario(duration=0.01)
    with pytest.raises(InvalidInputError, match=r"with tracking\(q_des, dq_des, ddq_des\), got"):
        simulate(scenario, controller=object())
    with pytest.raises(InvalidInputError, match="a controller for 3 joints, got one for 7"):
        simulate(scenario, controller=JointImpedanceController(model, 1.0, 1.0))
