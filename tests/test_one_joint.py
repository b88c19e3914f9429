"""A 1-joint robot through the whole ``estimate`` command: Pinocchio hands a 6×1 Jacobian
back as a (6,) array, which the wrench solve (and the page's tip force) must still take."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

import ndo_pin
import ndo_pin.sim as sim
from ndo_pin.cli import main
from ndo_pin.logs import record

PENDULUM = """<?xml version="1.0"?>
<robot name="pendulum">
  <link name="base"/>
  <link name="arm">
    <inertial><origin xyz="0 0 -0.25"/><mass value="1.0"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.001"/></inertial>
  </link>
  <joint name="swing" type="revolute">
    <parent link="base"/><child link="arm"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="50" velocity="5"/>
  </joint>
  <link name="tip"/>
  <joint name="tip_joint" type="fixed">
    <parent link="arm"/><child link="tip"/><origin xyz="0 0 -0.5"/>
  </joint>
</robot>
"""


def test_the_wrench_of_one_joint_explains_its_torque(tmp_path):
    (tmp_path / "pendulum.urdf").write_text(PENDULUM)
    model = ndo_pin.load_model(tmp_path / "pendulum.urdf")
    found = ndo_pin.estimate_wrench(model, [0.3], [2.0], "tip", force_only=True)
    assert found.rank == 1
    assert found.unobservable.shape == (6, 2)
    assert_allclose(found.residual, [0.0], atol=1e-12)
    # 2 N·m about y at 0.5 m: a 4 N force perpendicular to the arm
    assert_allclose(np.linalg.norm(found.force), 4.0, rtol=1e-12)


def test_estimate_runs_end_to_end_on_a_one_joint_robot(tmp_path, capsys):
    (tmp_path / "pendulum.urdf").write_text(PENDULUM)
    urdf = str(tmp_path / "pendulum.urdf")
    scenario = sim.Scenario(name="pendulum", robot=urdf)
    log = record(sim.simulate(scenario, duration=1.5), urdf, rate=500.0, seed=1)  # > 1 s quiet
    log.write_csv(tmp_path / "pendulum.csv")
    out = tmp_path / "out"
    args = ["estimate", str(tmp_path / "pendulum.csv"), "--robot", urdf, "--out", str(out)]
    assert main([*args, "--contacts"]) == 0
    assert "samples of 1 joints" in capsys.readouterr().out
    assert {"estimate.png", "replay.html", "contacts.png"} <= {p.name for p in out.iterdir()}
    assert main([*args, "--payload-frame", "tip"]) == 0
    printed = capsys.readouterr()
    assert "payload at tip: the mass is not identifiable from this log" in printed.out
    assert "± inf" not in printed.out
    assert "warning: payload at 'tip': the mass is not identifiable" in printed.err


def test_payload_on_one_joint_says_the_mass_is_not_identifiable(tmp_path):
    """One joint sees a load only through its moment about the axis: m·(p + c) with the COM
    along the arm, so m is not separable (the HAC step once raised on the unexcited columns'
    zero scores; before that the page printed "± inf kg" as if it were a measurement)."""
    (tmp_path / "pendulum.urdf").write_text(PENDULUM)
    urdf = str(tmp_path / "pendulum.urdf")
    log = record(sim.simulate(sim.Scenario(name="pendulum", robot=urdf), duration=2.0), urdf,
                 rate=500.0, seed=1)  # fmt: skip
    estimate = ndo_pin.estimate(ndo_pin.MomentumObserver(urdf), log)
    message = r"the mass is not identifiable from this log: its torques on 1 joint\(s\) do not"
    with pytest.warns(ndo_pin.residual.PayloadWarning, match=message):
        found = ndo_pin.estimate_payload(urdf, log, estimate, "tip")
    assert np.isinf(found.mass_std) and not found.significant
    assert np.all(np.isinf(found.com_std))  # c = h/m: not known without m
    assert {"mcy", "mcz"} <= set(found.unexcited)  # the axis, and the arm's own direction
