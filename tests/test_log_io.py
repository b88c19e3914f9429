"""JointLog files: CSV, Parquet and ROS bags (sqlite3, MCAP, ROS 1) round trips, messy files."""

from __future__ import annotations

import numpy as np
import pytest

import ndo_pin
import ndo_pin.sim as sim
from ndo_pin.errors import LogError, LogNotFoundError
from ndo_pin.logs import JointLog, LogCleaningWarning, record


@pytest.fixture(scope="module")
def recorded(arm3r):
    """A 1 s run of the paper's case 2 logged at 500 Hz by a degraded driver."""
    run = sim.simulate(sim.FRICTION_PAYLOAD, duration=1.0)
    return record(
        run,
        arm3r,
        rate=500.0,
        jitter=1e-3,
        encoder_resolution=2 * np.pi / 2**17,
        velocity_noise=0.01,
        torque_offset=0.3,
        torque_constant=2.0,
        current_resolution=1e-3,
        seed=1,
    )


def _assert_same(read: JointLog, log: JointLog, truth: bool = True) -> None:
    names = ["t", "q", "dq", "tau"] + (["f_ext", "f_dis", "labels"] if truth else [])
    for name in names:
        a, b = getattr(read, name), getattr(log, name)
        assert (a is None) == (b is None), name
        if a is not None:
            np.testing.assert_array_equal(a, b, err_msg=name)  # bit for bit
    assert read.joint_names == log.joint_names
    assert read.start_ns == log.start_ns
    np.testing.assert_array_equal(read.stamps_ns, log.stamps_ns)


def test_csv_and_parquet_round_trip_bit_for_bit(recorded, tmp_path):
    recorded.write_csv(tmp_path / "log.csv")
    _assert_same(JointLog.read_csv(tmp_path / "log.csv"), recorded)
    recorded.write_parquet(tmp_path / "log.parquet")
    _assert_same(JointLog.read_parquet(tmp_path / "log.parquet"), recorded)


@pytest.mark.parametrize("fmt", ["sqlite3", "mcap", "ros1"])
def test_bags_round_trip_bit_for_bit(recorded, tmp_path, fmt):
    path = tmp_path / ("log.bag" if fmt == "ros1" else "log")
    recorded.write_bag(path, topic="/arm/joint_states", format=fmt)
    _assert_same(JointLog.read_bag(path), recorded, truth=False)
    assert recorded.stamps_ns[0] == 1_700_000_000_000_000_000  # ROS-sized integer stamps


def test_bag_without_velocity_and_topic_choice(recorded, tmp_path):
    log = JointLog.from_arrays(recorded.t, recorded.q, recorded.tau, None, recorded.joint_names)
    log.write_bag(tmp_path / "bag", topic="/a")
    assert JointLog.read_bag(tmp_path / "bag", "/a").dq is None
    with pytest.raises(
        LogError, match=r"no JointState messages on '/b'; JointState topics \['/a'\]"
    ):
        JointLog.read_bag(tmp_path / "bag", "/b")
    with pytest.raises(LogNotFoundError, match="no such bag"):
        JointLog.read_bag(tmp_path / "missing")


def test_repeats_recorded_then_dropped_on_reading(arm3r, tmp_path):
    run = sim.simulate(sim.FRICTION_PAYLOAD, duration=1.0)
    log = record(run, arm3r, rate=200.0, repeat_probability=0.1, seed=4)
    repeats = int(np.sum(log.labels == "repeat"))
    assert repeats > 5
    log.write_bag(tmp_path / "bag", format="mcap")
    with pytest.warns(LogCleaningWarning, match=f"dropped {repeats} of {len(log)} rows"):
        read = JointLog.read_bag(tmp_path / "bag")
    assert read.cleaning.repeated == repeats and len(read) == len(log) - repeats
    np.testing.assert_array_equal(read.q, log.q[log.labels == "sample"])


MESSY = """\
t,q_a,q_b,dq_a,dq_b,tau_a,tau_b
0.00,0.1,0.2,0.0,0.0,1.0,2.0
0.01,0.1,0.2,0.1,0.0,1.0,2.0
-2.7e154,0.1,0.2,0.2,0.0,1.0,2.0
0.02,0.1,abc,0.3,0.0,1.0,2.0
0.03,0.1,0.2,0.4,0.0,1.0,2.0
0.03,0.1,0.2,0.5,0.0,1.0,2.0
0.04,0.1,0.2,0.4,nan,1.0,2.0
0.05,0.1,0.2,0.6,0.0,1.0,2.0
0.05,0.1,0.2,0.6,0.0,1.0,2.0
0.06,0.1,0.2,0.7,0.0
"""


def test_messy_csv_rows_are_dropped_and_counted(tmp_path):
    path = tmp_path / "messy.csv"
    path.write_text(MESSY)
    with pytest.warns(LogCleaningWarning, match="dropped 6 of 10 rows"):
        log = JointLog.read_csv(path)
    report = log.cleaning
    assert (report.malformed, report.absurd_stamp, report.non_increasing) == (2, 1, 2)
    assert report.non_finite == 1 and report.repeated == 0
    np.testing.assert_array_equal(log.t, [0.0, 0.01, 0.03, 0.05])
    np.testing.assert_allclose(np.diff(log.t), [0.01, 0.02, 0.02], rtol=1e-12)  # kept dt
    with pytest.raises(LogError, match=r"messy.csv: line 5: column 'q_b': expected a number"):
        JointLog.read_csv(path, clean=False)


def test_csv_column_map_and_errors(tmp_path):
    path = tmp_path / "driver.csv"
    path.write_text(
        "stamp_ns,pos0,eff0,other\n1700000000000000000,0.5,1.5,x\n1700000000001000001,0.6,1.6,y\n"
    )
    log = JointLog.read_csv(
        path, {"t": "stamp_ns", "q_j1": "pos0", "tau_j1": "eff0"}, time_unit="ns"
    )
    assert log.start_ns == 1_700_000_000_000_000_000 and log.joint_names == ("j1",)
    np.testing.assert_array_equal(log.t, [0.0, 0.001000001])  # ns resolution at 1.7e9 s
    with pytest.raises(LogError, match=r"missing columns \['tau_j1'\]"):
        JointLog.read_csv(path, {"t": "stamp_ns", "q_j1": "pos0"}, time_unit="ns")
    with pytest.raises(LogError, match=r"lacks: \['q_j1: position'\]"):
        JointLog.read_csv(path, {"t": "stamp_ns", "q_j1": "position"})
    with pytest.raises(LogNotFoundError, match="nothing.csv: no such log file"):
        JointLog.read_csv(tmp_path / "nothing.csv")
    with pytest.raises(LogError, match="not a readable Parquet file"):
        JointLog.read_parquet(path)


def test_csv_that_is_binary_or_has_no_samples(tmp_path):
    binary, bare = tmp_path / "binary.csv", tmp_path / "bare.csv"
    binary.write_bytes(b"t,q_j1,tau_j1\n0,\xff\xfe,1\n")
    bare.write_text("t,q_j1,tau_j1\n")
    with pytest.raises(LogError, match=r"binary.csv: expected a UTF-8 text CSV, got byte 0xff"):
        JointLog.read_csv(binary)
    with pytest.raises(LogError, match=r"bare.csv: no usable rows \(a header but no samples\)"):
        JointLog.read_csv(bare)


def test_record_degrades_as_asked(arm3r):
    run = sim.simulate(sim.FRICTION_PAYLOAD, duration=0.5)
    resolution = 1e-3
    log = record(run, arm3r, rate=100.0, jitter=3e-3, encoder_resolution=resolution, seed=2)
    np.testing.assert_allclose(log.q / resolution, np.rint(log.q / resolution), atol=1e-9)
    steps = np.rint(log.dt * 1e3)
    assert steps.min() < 10 < steps.max() and abs(np.mean(log.dt) - 0.01) < 1e-3
    clean = record(run, arm3r, torque_offset=0.5, torque_constant=3.0, seed=2)
    np.testing.assert_allclose(clean.tau, run.tau + 0.5, atol=1e-12)
    currents = clean.tau / 3.0
    np.testing.assert_allclose(clean.with_torque_from_current(currents, 3.0).tau, clean.tau)
    with pytest.raises(ndo_pin.InvalidInputError, match="rate <= 1000 Hz"):
        record(run, arm3r, rate=2000.0)
