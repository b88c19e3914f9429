"""JointLog: construction, cleaning of messy rows, joint order, torque from current."""

from __future__ import annotations

import warnings

import numpy as np
import pinocchio as pin
import pytest

import ndo_pin
from ndo_pin.errors import LogError
from ndo_pin.logs import JointLog, LogCleaningWarning


def _arrays(n=20, joints=3, seed=0):
    rng = np.random.default_rng(seed)
    t = np.arange(n) * 0.01
    return (
        t,
        rng.normal(size=(n, joints)),
        rng.normal(size=(n, joints)),
        rng.normal(size=(n, joints)),
    )


def test_from_arrays_keeps_clean_arrays_read_only():
    t, q, dq, tau = _arrays()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        log = JointLog.from_arrays(t, q, tau, dq=dq, joint_names=["a", "b", "c"])
    np.testing.assert_array_equal(log.q, q)
    assert log.cleaning.dropped == 0 and log.cleaning.rows_read == 20
    assert log.joint_names == ("a", "b", "c") and len(log) == 20 and log.n == 3
    np.testing.assert_allclose(log.dt, 0.01, rtol=1e-12)
    with pytest.raises(ValueError):
        log.q[0, 0] = 1.0
    assert JointLog.from_arrays(t, q, tau).joint_names == ("joint_1", "joint_2", "joint_3")


def test_messy_rows_are_dropped_and_counted():
    t, q, dq, tau = _arrays()
    t = t + 1.7e9  # ROS-like absolute stamps
    t[3] = -2.7e154  # absurd
    t[7] = t[6]  # non-increasing
    q[10], dq[10], tau[10], t[10] = q[9], dq[9], tau[9], t[9] + 0.001  # repeated sample
    q[12, 1] = np.nan  # NaN row
    t[15] = t[17] + 0.5  # a lone forward spike: only it goes
    with pytest.warns(LogCleaningWarning, match="dropped 5 of 20 rows"):
        log = JointLog.from_arrays(t, q, tau, dq=dq)
    report = log.cleaning
    assert (report.absurd_stamp, report.non_increasing, report.repeated, report.non_finite) == (
        1,
        2,
        1,
        1,
    )
    assert len(log) == 15 and np.all(np.diff(log.t) > 0)
    with pytest.raises(LogError, match=r"sample 3 \(counted from 0\) is absurd stamp"):
        JointLog.from_arrays(t, np.nan_to_num(q), tau, dq=dq, clean=False)


def test_shapes_and_names_are_checked():
    t, q, _dq, tau = _arrays()
    with pytest.raises(LogError, match=r"tau of shape \(20, 3\), got shape \(20, 2\)"):
        JointLog.from_arrays(t, q, tau[:, :2])
    with pytest.raises(LogError, match="unique joint names"):
        JointLog.from_arrays(t, q, tau, joint_names=["a", "a", "b"])
    with pytest.raises(LogError, match="no usable rows"):
        JointLog.from_arrays(t, np.full_like(q, np.nan), tau)


def test_for_model_reorders_and_lists_missing_and_extra_names(arm3r):
    names = ndo_pin.logs.model_joint_names(arm3r)
    t, q, dq, tau = _arrays()
    shuffled = JointLog.from_arrays(t, q, tau, dq=dq, joint_names=[names[2], names[0], names[1]])
    log = shuffled.for_model(arm3r)
    assert log.joint_names == names
    np.testing.assert_array_equal(log.q, q[:, [1, 2, 0]])
    np.testing.assert_array_equal(log.tau, tau[:, [1, 2, 0]])
    wrong = JointLog.from_arrays(t, q, tau, joint_names=[names[0], names[1], "finger"])
    with pytest.raises(LogError, match=rf"missing \['{names[2]}'\], extra \['finger'\]"):
        wrong.for_model(arm3r)


def test_for_model_drops_locked_joints_on_request():
    panda = ndo_pin.load_model("panda")
    fingers = [i for i in range(1, panda.njoints) if "finger" in panda.names[i]]
    locked = pin.buildReducedModel(panda, fingers, pin.neutral(panda))
    t = np.arange(5) * 1e-3
    q = np.random.default_rng(1).normal(size=(5, 9))
    full = JointLog.from_arrays(t, q, q, joint_names=panda.names[1:])
    with pytest.raises(LogError, match="drop_extra=True"):
        full.for_model(locked)
    assert full.for_model(locked, drop_extra=True).n == 7


def test_torque_from_current_and_rows():
    t, q, dq, tau = _arrays()
    log = JointLog.from_arrays(t, q, tau, dq=dq)
    current = np.ones((20, 3)) * [1.0, 2.0, -1.0]
    np.testing.assert_array_equal(
        log.with_torque_from_current(current, [0.5, 2.0, 3.0]).tau[0], [0.5, 4.0, -3.0]
    )
    with pytest.raises(LogError, match=r"current of shape \(20, 3\)"):
        log.with_torque_from_current(current[:5], 1.0)
    part = log.rows(5, 9)
    np.testing.assert_array_equal(part.t, t[5:9])
    assert part.dq.shape == (4, 3)


def test_continuous_joints_round_trip_between_angles_and_configuration():
    model = pin.Model()
    joint = model.addJoint(0, pin.JointModelRUBZ(), pin.SE3.Identity(), "spin")
    model.appendBodyToJoint(joint, pin.Inertia.FromSphere(1.0, 0.1), pin.SE3.Identity())
    model.addJoint(joint, pin.JointModelRY(), pin.SE3.Identity(), "tilt")
    angles = np.array([[0.3, -0.2], [3.0, 0.1]])
    q = ndo_pin.logs.configuration(model, angles)
    np.testing.assert_allclose(
        q[:, :2], np.column_stack([np.cos(angles[:, 0]), np.sin(angles[:, 0])])
    )
    np.testing.assert_allclose(ndo_pin.logs.positions(model, q), angles, atol=1e-15)
    assert ndo_pin.logs.model_joint_names("arm3r") == ("joint1", "joint2", "joint3")


@pytest.mark.parametrize(
    ("convert", "values", "message"),
    [
        ("configuration", np.zeros((4, 2)), r"positions of shape \(N, 3\) .*got shape \(4, 2\)"),
        ("configuration", np.zeros(3), r"got shape \(3,\)"),
        ("positions", np.zeros((4, 4)), r"q of shape \(N, 3\) .*got shape \(4, 4\)"),
        ("positions", [["a", "b", "c"]], "expected q as .*numbers"),
    ],
)
def test_configuration_and_positions_refuse_the_wrong_shape(convert, values, message):
    with pytest.raises(LogError, match=message):
        getattr(ndo_pin.logs, convert)("arm3r", values)


@pytest.mark.parametrize(
    ("values", "message"),
    [
        ([["0.1", "0.2"]] * 3, r"expected tau as numbers \(real: not complex, strings or booleans"),
        ([[True, False]] * 3, "expected tau as numbers"),
        ([[0.1, 0.2], [0.3]] * 2, "expected tau as numbers"),
    ],
)
def test_a_log_refuses_torques_that_are_not_real_numbers(values, message):
    # NumPy alone would read the strings and booleans as floats without a word
    with pytest.raises(LogError, match=message):
        JointLog.from_arrays([0.0, 0.1, 0.2], np.zeros((3, 2)), values)
