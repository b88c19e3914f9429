"""Bad input that escaped as foreign exceptions or silent results (issue 26 item 5): each is now
an NdoError whose message names the argument and what was expected."""

from __future__ import annotations

import os

import numpy as np
import pytest
from _logs import record
from _robots import true_panda

import ndo_pin
import ndo_pin.sim as sim
from ndo_pin.cli import main
from ndo_pin.errors import IdentificationError, InvalidInputError, LogError
from ndo_pin.logs import JointLog, read_log
from ndo_pin.logs import record as record_run


@pytest.fixture(scope="module")
def arm_log(arm3r):
    return record_run(sim.simulate(sim.FRICTION_PAYLOAD, duration=1.0), arm3r, rate=500.0)


@pytest.mark.parametrize("fmt", ["sqlite3", "mcap"])
def test_a_ros2_bag_named_like_a_ros1_bag_is_refused_when_written(arm_log, tmp_path, fmt):
    with pytest.raises(
        LogError, match=rf"run.bag: a {fmt} bag must be a directory not named \*.bag"
    ):
        arm_log.write_bag(tmp_path / "run.bag", format=fmt)
    assert os.listdir(tmp_path) == []  # nothing left that read_bag would then refuse
    arm_log.write_bag(tmp_path / "run", format=fmt)  # the same bag under a ROS 2 name reads
    np.testing.assert_array_equal(JointLog.read_bag(tmp_path / "run").q, arm_log.q)


def test_identify_without_regularization_says_why_it_needs_one(arm3r, arm_log):
    with pytest.raises(InvalidInputError, match=r"regularization = 0: the logs leave some"
                       r" parameters undetermined .*expected regularization > 0"):  # fmt: skip
        ndo_pin.identify(arm3r, arm_log, regularization=0)


@pytest.mark.parametrize("logs", [None, 3.0, "run.csv"])
def test_identify_names_logs_that_are_not_logs(arm3r, logs):
    expected = r"JointLogs \(read_log\(path\) reads one\), got " + type(logs).__name__
    with pytest.raises(
        InvalidInputError, match=r"expected logs as a JointLog or a list of " + expected
    ):
        ndo_pin.identify(arm3r, logs)


def test_identify_names_held_out_logs_that_are_not_logs(arm3r, arm_log):
    with pytest.raises(InvalidInputError, match=r"expected validate as a JointLog or a list"):
        ndo_pin.identify(arm3r, arm_log, validate=None)


@pytest.mark.parametrize("scale", [0, -0.01, float("nan")])
def test_identify_refuses_a_velocity_scale_that_is_not_positive(arm3r, arm_log, scale):
    with pytest.raises(InvalidInputError, match=r"velocity_scale"):
        ndo_pin.identify(arm3r, arm_log, velocity_scale=scale)
    if scale == 0:  # it used to run with 0.01 rad/s instead, silently
        with pytest.raises(InvalidInputError, match=r"expected velocity_scale > 0 \[rad/s\]"):
            ndo_pin.identify(arm3r, arm_log, velocity_scale=scale)


class _Short(ndo_pin.MomentumObserver):
    """An observer subclass whose update returns one joint too few."""

    def update(self, q, dq, tau, dt):
        return super().update(q, dq, tau, dt)[:-1]


def test_estimate_names_an_update_of_the_wrong_length(arm3r, arm_log):
    with pytest.raises(InvalidInputError, match=r"expected _Short.update to give f̂ as 3 real"
                       r" numbers, shape \(3,\) \[N·m\] \(the model's nv\), got float64 of shape"
                       r" \(2,\) at t = 0.002 s"):  # fmt: skip
        ndo_pin.estimate(_Short(arm3r), arm_log)


@pytest.fixture(scope="module")
def huge_torques(tmp_path_factory):
    """A Panda free-motion log whose torques were multiplied by 1e200 (a CSV)."""
    true, friction = true_panda()
    log = record(true, friction, 2.0, seed=1)
    path = tmp_path_factory.mktemp("huge") / "huge.csv"
    JointLog.from_arrays(log.t, log.q, log.tau * 1e200, dq=log.dq,
                         joint_names=log.joint_names).write_csv(path)  # fmt: skip
    return path


def test_identify_says_the_torques_are_not_this_robots(huge_torques, tmp_path, capsys):
    out = tmp_path / "identified.json"
    status = main(["identify", str(huge_torques), "--robot", "panda_arm", "--out", str(out)])
    error = capsys.readouterr().err
    assert status == 2
    assert len(error.strip().splitlines()) == 1, error
    assert "huge.csv: the logged torques are 9.88e+199× the model's gravity torque" in error
    assert "not torques in N·m of this robot" in error and "Clarabel" not in error
    assert not out.exists()
    log = read_log(huge_torques)
    scaled = JointLog.from_arrays(log.t, log.q, log.tau * 1e-196, dq=log.dq,
                                  joint_names=log.joint_names)  # fmt: skip  # x1e4: refused
    with pytest.raises(IdentificationError, match=r"refused: a fit to them would be no model"):
        ndo_pin.identify("panda_arm", scaled)
