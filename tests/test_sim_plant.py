"""The simulated plant: payload, friction, ripple, wrench, integration accuracy, f_dis."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from ndo_pin.errors import InvalidInputError, ModelError
from ndo_pin.friction import JointFriction
from ndo_pin.models.loading import load_model
from ndo_pin.sim.contacts import ContactForce
from ndo_pin.sim.payload import Payload, with_payload
from ndo_pin.sim.plant import Plant
from ndo_pin.sim.ripple import CoggingRipple, SinusoidalRipple

Q0 = np.array([0.3, 0.4, -0.6])
DQ0 = np.array([0.5, -0.4, 0.8])


@pytest.fixture(scope="module")
def model():
    return load_model("arm3r")


def _energy(model, data, q, dq):
    return pin.computeKineticEnergy(model, data, q, dq) + pin.computePotentialEnergy(model, data, q)


def test_payload_is_on_a_copy_and_adds_the_tip_gravity(model):
    mass_before = [inertia.mass for inertia in model.inertias]
    actual = with_payload(model, Payload(mass=3.0))
    assert [inertia.mass for inertia in model.inertias] == mass_before
    q = np.array([0.2, 0.3, -0.5])
    extra = pin.computeGeneralizedGravity(actual, actual.createData(), q) - (
        pin.computeGeneralizedGravity(model, model.createData(), q)
    )
    # A point mass m at the tip is the force (0, 0, −m g) there: its torque is −J_tᵀ m g e_z.
    data = model.createData()
    jac = pin.computeFrameJacobian(model, data, q, model.getFrameId("tip"), pin.LOCAL_WORLD_ALIGNED)
    np.testing.assert_allclose(extra, jac[:3].T @ np.array([0, 0, 3.0 * 9.81]), atol=1e-10)


def test_payload_rejects_bad_input(model):
    with pytest.raises(InvalidInputError, match="payload mass >= 0"):
        Payload(mass=-1.0)
    with pytest.raises(ModelError, match="frame named 'hand'"):
        with_payload(model, Payload(mass=1.0, frame="hand"))


def test_friction_forms_resist_motion_and_saturate():
    friction = JointFriction((2.0, 1.0), (0.5, 0.0), form="tanh", velocity_scale=0.01)
    np.testing.assert_allclose(friction.torque([1.0, -1.0]), [2.5, -1.0], atol=1e-12)
    band = JointFriction((2.0, 1.0), (0.0, 0.0), form="band", velocity_scale=0.1)
    np.testing.assert_allclose(band.torque([0.05, -0.5]), [1.0, -1.0], atol=1e-12)
    with pytest.raises(InvalidInputError, match="form in"):
        JointFriction((1.0,), (1.0,), form="sign")


def test_band_friction_inlined_in_the_plant_is_bit_identical(model):
    from ndo_pin.sim.drive import acceleration_function

    band = JointFriction((0.6, 0.7, 0.8), (0.2, 0.5, 1.0), (0.1, 0.0, -0.1), form="band",
                         velocity_scale=0.01)  # fmt: skip
    data = model.createData()
    accel = acceleration_function(model, data, band, (), (), (), ())
    tau = np.array([1.0, -2.0, 0.5])
    for dq in ([0.004, -0.02, 0.0], [-0.0, 0.01, -0.01], [5.0, -3.0, 1e-9]):  # in, edge, out
        dq = np.array(dq)
        expected = pin.aba(model, model.createData(), Q0, dq, tau - band.torque(dq))
        np.testing.assert_array_equal(accel(Q0, dq, 0.0, tau), expected)


def test_ripples_have_their_period():
    cog = CoggingRipple((2.0,), (3.0,), (0.0,))
    np.testing.assert_allclose(cog.torque([np.pi / 6], 0.0), [2.0], atol=1e-12)
    timed = SinusoidalRipple((1.5,), (2.0,), (0.0,))
    np.testing.assert_allclose(timed.torque([0.0], 0.125), [1.5], atol=1e-12)


def test_unforced_frictionless_plant_conserves_energy(model):
    plant = Plant(model, payload=Payload(mass=2.0))
    plant.reset(Q0, DQ0)
    data = plant.model.createData()
    e0 = _energy(plant.model, data, Q0, DQ0)
    gravity = pin.computeGeneralizedGravity(plant.model, data, Q0)
    for _ in range(1000):  # 1 s of free swinging under gravity, tau = 0
        plant.step(np.zeros(3), 1e-3)
    e1 = _energy(plant.model, data, plant.q, plant.dq)
    # RK4 at 1 ms: the energy drift stays below 1e-6 of the gravity scale |G| [J per rad].
    assert abs(e1 - e0) < 1e-6 * np.linalg.norm(gravity)
    assert np.linalg.norm(plant.q - Q0) > 0.1  # it really moved


def test_friction_dissipates_energy(model):
    plant = Plant(model, friction=JointFriction((1.0, 1.0, 1.0), (0.5, 0.5, 0.5)))
    plant.reset(Q0, DQ0)
    data = model.createData()
    e0 = _energy(model, data, Q0, DQ0)
    for _ in range(500):
        plant.step(np.zeros(3), 1e-3)
    assert _energy(model, data, plant.q, plant.dq) < e0 - 0.05


def test_halving_the_substep_changes_the_result_negligibly(model):
    def run(substeps):
        plant = Plant(
            model,
            payload=Payload(mass=1.0),
            friction=JointFriction((2.0, 2.0, 1.0), (1.0, 1.0, 0.5)),
            ripples=(CoggingRipple((1.0, 2.0, 1.0), (4.0, 4.0, 4.0), (0.0, 1.0, 2.0)),),
            substeps=substeps,
        )
        plant.reset(Q0, DQ0)
        tau = np.array([5.0, 40.0, 10.0])
        for _ in range(500):
            plant.step(tau, 2e-3)
        return plant.q, plant.dq

    q1, dq1 = run(2)  # h = 1 ms
    q2, dq2 = run(4)
    # The stiff tanh friction near q̇ = 0 dominates the error; still, halving h moves the
    # state by < 1e-6 rad, three decades below the 1e-3 rad tracking errors studied.
    np.testing.assert_allclose(q1, q2, atol=1e-6)
    np.testing.assert_allclose(dq1, dq2, atol=1e-5)
    assert np.abs(q1 - q2).max() > 0.0  # the two runs really differ in sub-step


def test_contact_torque_equals_the_wrench_through_fext(model):
    wrench = np.array([3.0, -2.0, 5.0, 0.4, -0.7, 0.2])
    plant = Plant(model, contacts=(ContactForce("tip", tuple(wrench)),))
    plant.reset(Q0, DQ0)
    tau = np.array([1.0, 30.0, 8.0])
    # The other way: ABA with the wrench as an external force on the tip's parent joint,
    # moved to the world origin (n + p × f) and into the joint frame.
    data = model.createData()
    frame = model.frames[model.getFrameId("tip")]
    pin.framesForwardKinematics(model, data, Q0)
    origin = data.oMf[model.getFrameId("tip")].translation
    fext = [pin.Force.Zero() for _ in range(model.njoints)]
    at_world = pin.Force(wrench[:3], wrench[3:] + np.cross(origin, wrench[:3]))
    fext[frame.parentJoint] = data.oMi[frame.parentJoint].actInv(at_world)
    expected = pin.aba(model, data, Q0, DQ0, tau, fext)
    np.testing.assert_allclose(plant.acceleration(tau), expected, atol=1e-10)
    jac = pin.computeFrameJacobian(
        model, data, Q0, model.getFrameId("tip"), pin.LOCAL_WORLD_ALIGNED
    )
    np.testing.assert_allclose(plant.external_torque(), jac.T @ wrench, atol=1e-12)


def test_contact_acts_over_its_window_only(model):
    wrench = (0.0, 0.0, 4.0, 0.0, 0.0, 0.0)
    plant = Plant(model, contacts=(ContactForce("tip", wrench, start=1.0, end=2.0),))
    data = model.createData()
    jac = pin.computeFrameJacobian(
        model, data, Q0, model.getFrameId("tip"), pin.LOCAL_WORLD_ALIGNED
    )
    for t, scale in ((0.999, 0.0), (1.0, 1.0), (1.999, 1.0), (2.0, 0.0)):
        plant.reset(Q0, DQ0, t=t)
        np.testing.assert_allclose(plant.external_torque(), scale * 4.0 * jac[2], atol=1e-12)
    plant.reset(Q0, DQ0, t=2.0)
    plant.step(np.zeros(3), 1e-3)
    assert plant.t == pytest.approx(2.001, abs=1e-12)
    with pytest.raises(InvalidInputError, match="6 finite numbers"):
        ContactForce("tip", (1.0, 2.0))
    with pytest.raises(InvalidInputError, match="start < end"):
        ContactForce("tip", wrench, start=2.0, end=1.0)
    with pytest.raises(ModelError, match="frame named 'hand'"):
        Plant(model, contacts=(ContactForce("hand", wrench),))


def test_payload_is_picked_up_at_its_attach_time(model):
    late = Plant(model, payload=Payload(mass=2.0, attach_time=0.5))
    held = Plant(model, payload=Payload(mass=2.0))
    bare = Plant(model)
    tau = np.array([1.0, 30.0, 8.0])
    for t, same_as in ((0.0, bare), (0.499, bare), (0.5, held), (1.0, held)):
        for plant in (late, same_as):
            plant.reset(Q0, DQ0, t=t)
        np.testing.assert_allclose(late.acceleration(tau), same_as.acceleration(tau), atol=1e-12)
    assert np.abs(held.acceleration(tau) - bare.acceleration(tau)).max() > 1.0
    with pytest.raises(InvalidInputError, match="attach_time >= 0"):
        Payload(mass=1.0, attach_time=-1.0)


def test_plant_model_with_armature_is_the_true_robot(model):
    actual = pin.Model(model)
    actual.armature[:] = (0.1, 0.2, 0.05)
    plant = Plant(model, actual=actual)
    plant.reset(Q0, DQ0)
    tau = np.array([1.0, 30.0, 8.0])
    ddq = plant.acceleration(tau)
    data = model.createData()
    # Armature adds diag(I_a) q̈ to the torque the nominal model needs: f_dis = −I_a q̈.
    np.testing.assert_allclose(plant.disturbance(tau), -actual.armature * ddq, atol=1e-10)
    m_actual = pin.crba(model, data, Q0) + np.diag(actual.armature)
    np.testing.assert_allclose(
        m_actual @ ddq, tau - pin.rnea(model, data, Q0, DQ0, 0 * DQ0), atol=1e-10
    )
    assert np.all(model.armature == 0.0)  # the nominal model is untouched
    with pytest.raises(ModelError, match="nv = 3 like the nominal"):
        Plant(model, actual=load_model("ur5"))


def test_disturbance_is_what_the_nominal_model_cannot_explain(model):
    friction = JointFriction((2.0, 1.0, 0.5), (1.0, 0.5, 0.2))
    ripple = SinusoidalRipple((1.0, 2.0, 0.5), (0.5, 0.5, 0.5), (0.0, 0.0, 0.0))
    plant = Plant(model, friction=friction, ripples=(ripple,))
    plant.reset(Q0, DQ0, t=0.3)
    tau = np.array([1.0, 30.0, 8.0])
    # Without a payload the model is exact, so f_dis is just ripple − friction.
    expected = ripple.torque(Q0, 0.3) - friction.torque(DQ0)
    np.testing.assert_allclose(plant.disturbance(tau), expected, atol=1e-10)


def test_payload_disturbance_matches_the_model_difference(model):
    plant = Plant(model, payload=Payload(mass=2.0))
    plant.reset(Q0, DQ0)
    tau = np.array([1.0, 30.0, 8.0])
    ddq = plant.acceleration(tau)
    actual, data = plant.model, plant.model.createData()
    nominal_data = model.createData()
    # f_dis = (M_nom − M_act) q̈ + (h_nom − h_act): the nominal view of the payload's load.
    expected = pin.rnea(model, nominal_data, Q0, DQ0, ddq) - pin.rnea(actual, data, Q0, DQ0, ddq)
    np.testing.assert_allclose(plant.disturbance(tau), expected, atol=1e-10)


def test_plant_rejects_bad_input(model):
    plant = Plant(model)
    with pytest.raises(InvalidInputError, match=r"tau of shape \(3,\)"):
        plant.step(np.zeros(2), 1e-3)
    with pytest.raises(InvalidInputError, match="dt > 0"):
        plant.step(np.zeros(3), 0.0)
    with pytest.raises(InvalidInputError, match="for 3 joints, got 2"):
        Plant(model, friction=JointFriction((1.0, 1.0), (1.0, 1.0)))
    with pytest.raises(InvalidInputError, match="substeps as an integer"):
        Plant(model, substeps=0)
    with pytest.raises(InvalidInputError, match="substeps as an integer >= 1, got True"):
        Plant(model, substeps=True)
    plant.reset(Q0, DQ0)
    with pytest.raises(InvalidInputError, match="became non-finite"):
        plant.step(np.full(3, 1e300), 1e-3)
    np.testing.assert_array_equal(plant.q, Q0)  # the state is unchanged


def _two_link(first_joint):
    m = pin.Model()
    inertia = np.diag([0.02, 0.02, 0.01])
    j1 = m.addJoint(0, first_joint, pin.SE3.Identity(), "j1")
    m.appendBodyToJoint(
        j1, pin.Inertia(1.0, np.array([0.0, 0.0, -0.5]), inertia), pin.SE3.Identity()
    )
    j2 = m.addJoint(j1, pin.JointModelRY(), pin.SE3(np.eye(3), np.array([0.0, 0.0, -1.0])), "j2")
    m.appendBodyToJoint(
        j2, pin.Inertia(0.5, np.array([0.0, 0.0, -0.3]), inertia), pin.SE3.Identity()
    )
    return m


@pytest.mark.parametrize("substeps", [1, 3])
def test_manifold_plant_follows_the_same_motion_as_the_flat_one(substeps):
    # An unbounded revolute joint (q as cos, sin; nq != nv, moved by pin.integrate) and a
    # plain one (q an angle; q + v) are the same pendulum: the two RK4 paths agree.
    motions = []
    for joint in (pin.JointModelRUBX(), pin.JointModelRX()):
        m = _two_link(joint)
        plant = Plant(m, friction=JointFriction(np.full(2, 0.1), np.zeros(2)), substeps=substeps)
        plant.reset(pin.integrate(m, pin.neutral(m), np.array([0.7, -0.4])), np.array([0.3, 0.1]))
        for _ in range(400):
            plant.step(np.array([0.2, -0.1]), 1e-3)
        q = plant.q
        angle = np.arctan2(q[1], q[0]) if m.nq == 3 else q[0]
        motions.append(np.concatenate([[angle, q[-1]], plant.dq]))
    assert _two_link(pin.JointModelRUBX()).nq == 3
    np.testing.assert_allclose(motions[0], motions[1], rtol=0.0, atol=1e-12)
    assert abs(motions[1][0] - 0.7) > 0.1  # it moved
