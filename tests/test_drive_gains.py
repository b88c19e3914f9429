"""Logs of motor currents, drive gains, and UR recordings read as ur_rtde writes them."""

from __future__ import annotations

import json

import numpy as np
import pytest

import ndo_pin
from ndo_pin import DriveGains, JointLog
from ndo_pin.errors import InvalidInputError, LogError
from ndo_pin.logs import read_log
from ndo_pin.logs.rtde import UR_JOINTS, read_rtde_csv, write_rtde_csv

NAMES = ("a", "b", "c")
K = np.array([10.0, 8.0, 4.0])
I0 = np.array([0.1, -0.2, 0.05])


@pytest.fixture(scope="module")
def current_log() -> JointLog:
    rng = np.random.default_rng(3)
    t = np.arange(200) * 2e-3
    q = np.sin(np.outer(t, [1.0, 2.0, 3.0]))
    return JointLog.from_arrays(
        t, q, dq=np.cos(np.outer(t, [1.0, 2.0, 3.0])), joint_names=NAMES,
        current=rng.normal(0.0, 1.0, (200, 3)),
    )  # fmt: skip


def test_a_log_of_currents_has_no_torques_until_gains_make_them(current_log):
    assert current_log.tau is None and current_log.current.shape == (200, 3)
    assert not current_log.current.flags.writeable
    gains = DriveGains(NAMES[::-1], K[::-1], I0[::-1])  # another order: matched by name
    log = current_log.with_drive_gains(gains)
    np.testing.assert_allclose(log.tau, K * (current_log.current - I0), rtol=1e-15)
    np.testing.assert_array_equal(log.current, current_log.current)  # kept
    np.testing.assert_array_equal(log.rows(10, 20).current, current_log.current[10:20])
    np.testing.assert_array_equal(log.cleaned().current, current_log.current)
    with pytest.raises(LogError, match=r"expected drive gains for every joint.*lack \['c'\]"):
        current_log.with_drive_gains(DriveGains(("a", "b"), K[:2]))
    torque_log = JointLog.from_arrays(current_log.t, current_log.q, log.tau, joint_names=NAMES)
    with pytest.raises(LogError, match="expected motor currents .* the log has none"):
        torque_log.with_drive_gains(gains)
    with pytest.raises(InvalidInputError, match="expected gains as a DriveGains"):
        current_log.with_drive_gains(K)
    with pytest.raises(LogError, match="expected joint torques tau .* or motor currents"):
        JointLog.from_arrays(current_log.t, current_log.q)


def test_estimate_and_identify_refuse_currents_without_gains(current_log, arm3r, tmp_path):
    log = JointLog.from_arrays(
        current_log.t, current_log.q, dq=current_log.dq, current=current_log.current,
        joint_names=ndo_pin.logs.model_joint_names(arm3r),
    )  # fmt: skip
    wanted = r"needs joint torques \[N·m\], the log has motor currents \[A\] only.*with_drive_gains"
    with pytest.raises(LogError, match="estimate " + wanted):
        ndo_pin.estimate(ndo_pin.MomentumObserver(arm3r, 20.0), log)
    with pytest.raises(LogError, match="identify " + wanted):
        ndo_pin.identify(arm3r, [log])
    with pytest.raises(LogError, match="a bag .*needs joint torques"):
        log.write_bag(tmp_path / "bag")


def test_current_columns_round_trip_csv_and_parquet_and_the_column_map(current_log, tmp_path):
    for suffix in ("csv", "parquet"):
        path = tmp_path / f"log.{suffix}"
        getattr(current_log, f"write_{suffix}")(path)
        back = read_log(path)
        assert back.tau is None and back.joint_names == NAMES
        np.testing.assert_array_equal(back.current, current_log.current)  # bit for bit
    text = (tmp_path / "log.csv").read_text()
    assert "current_a" in text.splitlines()[1] and "tau_a" not in text
    (tmp_path / "other.csv").write_text("stamp,pos,vel,amps\n0,1,0,0.5\n0.01,1.1,0,0.6\n")
    log = read_log(
        tmp_path / "other.csv", columns={"t": "stamp", "q_j": "pos", "current_j": "amps"}
    )
    np.testing.assert_array_equal(log.current[:, 0], [0.5, 0.6])
    both = current_log.with_drive_gains(DriveGains(NAMES, K))
    both.write_csv(tmp_path / "both.csv")
    back = read_log(tmp_path / "both.csv")
    np.testing.assert_array_equal(back.tau, both.tau)
    np.testing.assert_array_equal(back.current, both.current)


def test_rtde_recordings_are_read_as_written(tmp_path):
    t = np.arange(50) * 2e-3
    q = np.sin(np.outer(t, np.arange(1, 7)))
    i = np.cos(np.outer(t, np.arange(1, 7)))
    log = JointLog.from_arrays(t, q, dq=0.5 * q, current=i, joint_names=UR_JOINTS)
    path = tmp_path / "rtde.csv"
    write_rtde_csv(log, path, start=1234.5, target_moment=100.0 + i)
    header = path.read_text().splitlines()[0].split(",")
    for field in ("timestamp", "actual_q_0", "actual_qd_5", "actual_current_3", "target_moment_0"):
        assert field in header
    back = read_log(path)  # detected by its header
    assert back.joint_names == UR_JOINTS and back.tau is None
    np.testing.assert_allclose(back.t, t + 1234.5, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(back.q, q)
    np.testing.assert_array_equal(back.dq, 0.5 * q)
    np.testing.assert_array_equal(back.current, i)  # actual_current, not target_moment
    named = read_rtde_csv(path, joint_names=[f"j{k}" for k in range(6)])
    assert named.joint_names[0] == "j0"
    with pytest.raises(LogError, match="expected 6 joint names for actual_q_0…actual_q_5, got 2"):
        read_rtde_csv(path, joint_names=["x", "y"])
    (tmp_path / "no_current.csv").write_text(
        "timestamp,actual_q_0,target_moment_0\n0,0.1,2\n0.002,0.2,3\n"
    )
    with pytest.raises(LogError, match="expected the measured motor currents actual_current_0"):
        read_log(tmp_path / "no_current.csv")
    with pytest.raises(LogError, match="expected a ur_rtde recording with columns 'timestamp'"):
        read_rtde_csv(_plain(tmp_path))


def _plain(tmp_path):
    path = tmp_path / "plain.csv"
    path.write_text("t,q_a,tau_a\n0,1,2\n0.1,1,2\n")
    return path


def test_drive_gains_json_and_in_an_identification_file(tmp_path):
    gains = DriveGains(NAMES, K, I0, k_std=[0.1, np.nan, 0.2], calibrated=(True, False, True))
    assert gains.nominal_joints == ("b",)
    gains.save(tmp_path / "g.json")
    data = json.loads((tmp_path / "g.json").read_text())
    assert data["k_std"] == [0.1, None, 0.2] and data["calibrated"] == [True, False, True]
    back = DriveGains.load(tmp_path / "g.json")
    np.testing.assert_array_equal(back.k, K)
    np.testing.assert_array_equal(back.offset, I0)
    assert np.isnan(back.k_std[1]) and back.calibrated == gains.calibrated
    (tmp_path / "id.json").write_text(json.dumps({"format": "x", "drive_gains": data}))
    np.testing.assert_array_equal(DriveGains.load(tmp_path / "id.json").k, K)
    (tmp_path / "none.json").write_text(json.dumps({"format": "x", "drive_gains": None}))
    with pytest.raises(InvalidInputError, match="holds no drive gains"):
        DriveGains.load(tmp_path / "none.json")
    with pytest.raises(InvalidInputError, match="does not exist"):
        DriveGains.load(tmp_path / "missing.json")
    with pytest.raises(InvalidInputError, match=r"expected k > 0 \[N·m/A\] per joint"):
        DriveGains(NAMES, [1.0, -1.0, 1.0])
    with pytest.raises(InvalidInputError, match=r"expected k \[N·m/A\] as 3 finite numbers"):
        DriveGains(NAMES, [1.0, 2.0])
    bad = dict(data, k=[1.0, "x", 2.0])
    (tmp_path / "bad.json").write_text(json.dumps(bad))
    with pytest.raises(InvalidInputError, match=r"bad.json: expected k \[N·m/A\] as 3 finite"):
        DriveGains.load(tmp_path / "bad.json")
    with pytest.raises(Exception, match="frozen|cannot assign"):
        gains.k = K


def test_the_cli_column_map_takes_currents(tmp_path, arm3r, capsys):
    from ndo_pin.cli import main
    from ndo_pin.logs import model_joint_names

    names = model_joint_names(arm3r)
    t = np.arange(300) * 1e-3
    q = 0.1 * np.sin(np.outer(t, [1.0, 2.0, 3.0]))
    rows = np.column_stack([t, q, 0.1 * np.cos(np.outer(t, [1.0, 2.0, 3.0])), 0.2 + q])
    header = "stamp,p0,p1,p2,v0,v1,v2,a0,a1,a2"
    np.savetxt(tmp_path / "driver.csv", rows, delimiter=",", header=header, comments="")
    ndo_pin.DriveGains.from_nominal(names, 2.0).save(tmp_path / "gains.json")
    columns = ["t=stamp"] + [
        f"{field}_{name}={prefix}{i}"
        for field, prefix in (("q", "p"), ("dq", "v"), ("current", "a"))
        for i, name in enumerate(names)
    ]
    gains = str(tmp_path / "gains.json")
    argv = ["estimate", str(tmp_path / "driver.csv"), "--robot", "arm3r", "--no-page",
            "--out", str(tmp_path / "out"), "--drive-gains", gains]  # fmt: skip
    assert main(argv + [x for c in columns for x in ("--column", c)]) == 0
    assert "torques from motor currents with drive gains" in capsys.readouterr().out
