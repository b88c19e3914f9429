"""Log files that broke the readers (issue 18): each is one LogError naming the file and what
was expected, never a foreign exception, a hang or a silently wrong read."""

from __future__ import annotations

import io
import os
import signal
import warnings

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

import ndo_pin.logs.paths as paths
import ndo_pin.sim as sim
from ndo_pin.cli import main
from ndo_pin.errors import LogError
from ndo_pin.logs import JointLog, read_log, record

N = 20
T = np.arange(N) * 1e-3
Q = np.random.default_rng(0).normal(size=(N, 2))
TAU = np.random.default_rng(1).normal(size=(N, 2))


@pytest.fixture
def log():
    labels = ["x\ny", 'say "a,b"', *["s"] * (N - 2)]
    return JointLog.from_arrays(T, Q, TAU, joint_names=["a", "b"], labels=labels, start_ns=7)


def _table(path, t=T, metadata=None, **extra):
    table = pa.table({"t": t, "q_a": Q[:, 0], "tau_a": TAU[:, 0], **extra})
    pq.write_table(table.replace_schema_metadata(metadata), path)
    return path


def test_an_empty_parquet_file_is_refused_also_by_the_cli(tmp_path, capsys):
    path = tmp_path / "empty.parquet"
    columns = {name: pa.array([], pa.float64()) for name in ("t", "q_a", "tau_a")}
    pq.write_table(pa.table(columns), path)
    with pytest.raises(LogError, match=r"empty.parquet: expected at least one sample, got 0"):
        read_log(path)
    status = main(["estimate", str(path), "--robot", "arm3r", "--out", str(tmp_path / "out")])
    assert status == 2 and "got 0 rows" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("key", "value", "match"),
    [
        ("ndo_pin.start_ns", "abc", r"'ndo_pin.start_ns': expected an integer \[ns\].* got 'abc'"),
        ("ndo_pin.start_ns", "1.5", r"'ndo_pin.start_ns': expected an integer \[ns\].* got '1.5'"),
        ("ndo_pin.joint_names", "[a", r"'ndo_pin.joint_names': expected a JSON list of strings"),
        ("ndo_pin.joint_names", "5", r"'ndo_pin.joint_names': expected a JSON list .* got '5'"),
        ("ndo_pin.joint_names", b"\xff", r"'ndo_pin.joint_names': expected UTF-8 text"),
    ],
)
def test_parquet_metadata_is_checked(tmp_path, key, value, match):
    with pytest.raises(LogError, match=match):
        read_log(_table(tmp_path / "m.parquet", metadata={key: value}))


def test_foreign_metadata_keys_in_any_encoding_are_ignored(tmp_path):
    log = read_log(_table(tmp_path / "m.parquet", metadata={b"\xff\xfe": b"\x80"}))
    np.testing.assert_array_equal(log.t, T)


@pytest.mark.parametrize("kind", [pa.timestamp("ms"), pa.duration("ms"), pa.timestamp("us")])
def test_parquet_time_types_are_converted_by_their_unit(tmp_path, kind):
    counts = 1_700_000_000_000 + np.arange(N, dtype=np.int64)  # 1 ms steps in ms
    scale = {"ms": 1, "us": 1000}[kind.unit]
    log = read_log(_table(tmp_path / "t.parquet", t=pa.array(counts * scale, kind)))
    steps = log.stamps_ns - log.start_ns  # was t = 0, 1, 2 ... s (raw counts)
    np.testing.assert_array_equal(steps, np.arange(N) * 1_000_000)
    assert log.start_ns == 1_700_000_000_000 * 1_000_000


def test_parquet_ns_stamps_must_be_integers_within_int64(tmp_path):
    with pytest.raises(LogError, match=r"column 't': expected integer nanoseconds .* got double"):
        read_log(_table(tmp_path / "f.parquet"), time_unit="ns")  # was: 19 of 20 rows dropped
    unsigned = pa.array(2**63 + np.arange(N, dtype=np.uint64) * 1000, pa.uint64())
    with pytest.raises(LogError, match=r"stamps_ns within int64 \(< 2\*\*63\)"):
        read_log(_table(tmp_path / "u.parquet", t=unsigned), time_unit="ns")


def _alarm(signum, frame):
    raise TimeoutError("the reader blocked")


def test_a_fifo_or_a_device_is_refused_before_opening(tmp_path, monkeypatch):
    os.mkfifo(tmp_path / "f.bag")
    os.mkfifo(tmp_path / "f.csv")
    os.symlink("/dev/zero", tmp_path / "z.bag")
    os.symlink("/dev/zero", tmp_path / "z.parquet")
    (tmp_path / "bagdir").mkdir()
    os.mkfifo(tmp_path / "bagdir" / "metadata.yaml")
    monkeypatch.chdir(tmp_path)
    # A reader that opens a FIFO blocks forever: the alarm turns that into a failure
    # (this waits on real time only if the check regresses).
    previous = signal.signal(signal.SIGALRM, _alarm)
    messages = []
    try:
        for name in ("f.bag", "f.csv", "z.bag", "z.parquet", "bagdir"):
            signal.alarm(10)
            with pytest.raises(LogError) as caught:
                read_log(name)
            signal.alarm(0)
            messages.append(str(caught.value))
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)
    assert messages == [
        "f.bag: expected a regular bag file or a bag directory, got a FIFO",
        "f.csv: expected a regular log file, got a FIFO",
        "z.bag: expected a regular bag file or a bag directory, got a character device",
        "z.parquet: expected a regular log file, got a character device",
        "bagdir/metadata.yaml: expected a regular file in the bag, got a FIFO",
    ]


@pytest.mark.parametrize(
    ("data", "match"),
    [
        (b"\xfd" + bytes(range(256)) * 8, r"not a readable ROS bag \(UnicodeDecodeError"),
        (b"#ROSBAG V2.0\n" + b"\x00" * 64, r"not a readable ROS bag \("),
    ],
)
def test_foreign_errors_of_rosbags_become_log_errors(tmp_path, data, match):
    (tmp_path / "r.bag").write_bytes(data)
    with pytest.raises(LogError, match=r"r.bag: " + match):
        read_log(tmp_path / "r.bag")


def test_a_tiny_mcap_and_a_binary_metadata_file_are_log_errors(tmp_path):
    (tmp_path / "m").mkdir()
    (tmp_path / "m" / "m.mcap").write_bytes(b"\x89MCAP0\r\n")
    with pytest.raises(LogError, match=r"m.mcap: not a readable ROS bag"):
        read_log(tmp_path / "m" / "m.mcap")
    (tmp_path / "b").mkdir()
    (tmp_path / "b" / "metadata.yaml").write_bytes(bytes(range(128, 256)))
    with pytest.raises(LogError, match=r"b: not a readable ROS bag \(UnicodeDecodeError"):
        read_log(tmp_path / "b")


def test_csv_fields_and_arguments_are_checked(tmp_path, log):
    path = tmp_path / "big.csv"
    path.write_text('t,q_a,tau_a\n0,1,2\n0.001,"' + "1" * 200_000 + '",3\n0.002,1,3\n')
    with pytest.warns(match="1 malformed"):
        assert len(read_log(path)) == 2  # the row over csv's field limit is counted
    with pytest.raises(LogError, match=r"line 3: unreadable CSV \(field larger than field limit"):
        read_log(path, clean=False)
    log.write_csv(tmp_path / "log.csv")
    for delimiter in ("", ",,", None, 5, '"'):
        with pytest.raises(LogError, match=r"expected delimiter as one character"):
            JointLog.read_csv(tmp_path / "log.csv", delimiter=delimiter)
    with pytest.raises(LogError, match=r"expected columns as a mapping .* got \[1, 2\]"):
        read_log(tmp_path / "log.csv", columns=[1, 2])
    with pytest.raises(LogError, match=r"a bag has no columns, time_unit"):
        read_log(tmp_path, columns={"t": "x"}, time_unit="ns")


def test_an_unreadable_csv_is_a_log_error(tmp_path, monkeypatch):
    # The tests run as root, for whom chmod 000 does not stop a read: the refusal is
    # simulated at the one place the package opens a log for reading.
    path = tmp_path / "log.csv"
    path.write_text("t,q_a,tau_a\n0,1,2\n")

    def refuse(*args, **kwargs):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(paths, "open", refuse, raising=False)
    with pytest.raises(LogError, match=r"log.csv: cannot open the log file \(Permission denied"):
        read_log(path)


def test_csv_byte_order_marks_and_file_objects(tmp_path, log):
    text = "t,q_a,tau_a\n0,1,2\n0.001,1,3\n"
    path = tmp_path / "bom.csv"
    path.write_text(text, encoding="utf-8-sig")
    assert read_log(path).joint_names == ("a",)  # was: got ['\ufefft', ...]
    with open(path, encoding="utf-8") as stream:  # the BOM left in a text stream
        assert JointLog.read_csv(stream).joint_names == ("a",)
    binary = io.BytesIO(path.read_bytes())
    np.testing.assert_array_equal(JointLog.read_csv(binary).tau[:, 0], [2.0, 3.0])
    assert not binary.closed  # the caller's file stays open
    log.write_csv(tmp_path / "log.csv")
    with open(tmp_path / "log.csv", "rb") as stream:
        np.testing.assert_array_equal(JointLog.read_csv(stream).q, log.q)


def test_labels_with_line_breaks_and_quotes_round_trip(tmp_path, log):
    log.write_csv(tmp_path / "log.csv")
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no phantom malformed row
        read = read_log(tmp_path / "log.csv")
    np.testing.assert_array_equal(read.labels, log.labels)
    np.testing.assert_array_equal(read.t, log.t)
    assert read.start_ns == 7


def test_a_franka_log_reads_its_joints_not_the_desired_positions(tmp_path):
    names = [f"q_{i}" for i in range(1, 8)] + [f"q_d{i}" for i in range(1, 8)]
    names += [f"dq_{i}" for i in range(1, 8)] + [f"tau_{i}" for i in range(1, 8)]
    values = np.random.default_rng(2).normal(size=(5, len(names)))
    lines = ["t," + ",".join(names)]
    lines += [",".join(map(repr, [k * 1e-3, *row])) for k, row in enumerate(values.tolist())]
    (tmp_path / "franka.csv").write_text("\n".join(lines) + "\n")
    log = read_log(tmp_path / "franka.csv")
    assert log.joint_names == tuple(str(i) for i in range(1, 8))  # not "d1" … "d7"
    np.testing.assert_array_equal(log.q, values[:, :7])
    np.testing.assert_array_equal(log.tau, values[:, 21:])
    mapped = read_log(tmp_path / "franka.csv", columns={"t": "t", "q_j": "q_d1", "tau_j": "tau_1"})
    assert mapped.joint_names == ("j",)  # a map of per-joint columns defines the joints
    np.testing.assert_array_equal(mapped.q[:, 0], values[:, 7])


def test_missing_columns_name_joint_names_as_the_way_out(tmp_path):
    (tmp_path / "x.csv").write_text("t,q_a,dq_a,tau_a,q_b,tau_b\n0,1,2,3,4,5\n")
    with pytest.raises(LogError, match=r"expected dq for every joint or none.*joint_names=\["):
        read_log(tmp_path / "x.csv")
    (tmp_path / "y.csv").write_text("t,pos,eff\n0,1,2\n")
    with pytest.raises(LogError, match=r"pairs of columns 'q_<joint>' and 'tau_<joint>'.*joint_n"):
        read_log(tmp_path / "y.csv")


def test_ignore_extra_joints_takes_a_gripper_without_velocities_or_truth(tmp_path, arm3r):
    arm = record(sim.simulate(sim.FRICTION_PAYLOAD, duration=0.2), arm3r, rate=500.0)
    rng = np.random.default_rng(3)
    columns = {"t": arm.t}
    for prefix in ("q", "dq", "tau", "f_ext"):
        for i, joint in enumerate(arm.joint_names):
            columns[f"{prefix}_{joint}"] = getattr(arm, prefix)[:, i]
    columns["q_finger"] = rng.normal(size=len(arm))  # q and tau, no dq and no f_ext
    columns["tau_finger"] = rng.normal(size=len(arm))
    pq.write_table(pa.table(columns), tmp_path / "gripper.parquet")
    out = tmp_path / "out"
    command = ["estimate", str(tmp_path / "gripper.parquet"), "--robot", "arm3r", "--no-page"]
    assert main([*command, "--out", str(out)]) == 2  # the finger is a joint the arm lacks
    assert main([*command, "--out", str(out), "--ignore-extra-joints"]) == 0
    assert (out / "estimate.csv").is_file()


@pytest.mark.parametrize("fmt", ["sqlite3", "mcap", "ros1"])
def test_every_bag_the_package_writes_it_reads(tmp_path, log, fmt):
    right, wrong = ("run.bag", "run") if fmt == "ros1" else ("run", "run.bag")
    with pytest.raises(LogError, match=rf"{wrong}: a {fmt} bag must be"):
        log.write_bag(tmp_path / wrong, format=fmt)  # was written, then unreadable
    assert sorted(os.listdir(tmp_path)) == []
    log.write_bag(tmp_path / right, format=fmt)
    read = read_log(tmp_path / right)
    np.testing.assert_array_equal(read.stamps_ns, log.stamps_ns)
    np.testing.assert_array_equal(read.tau, log.tau)
    assert sorted(os.listdir(tmp_path)) == [right]  # no staging folder left


def test_a_failed_write_leaves_nothing_behind(tmp_path, log, monkeypatch):
    log.write_csv(tmp_path / "old.csv")
    before = (tmp_path / "old.csv").read_bytes()
    import ndo_pin.logs.csv_io as csv_io

    def broken(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(csv_io.np, "column_stack", broken)  # fails after the header
    with pytest.raises(OSError, match="No space"):
        log.write_csv(tmp_path / "old.csv")
    assert (tmp_path / "old.csv").read_bytes() == before  # the old file, whole
    assert sorted(os.listdir(tmp_path)) == ["old.csv"]
    monkeypatch.undo()
    for writer, name in ((log.write_parquet, "new.parquet"), (log.write_bag, "new")):
        monkeypatch.setattr(os, "replace", broken)
        with pytest.raises(OSError):
            writer(tmp_path / name)
        monkeypatch.undo()
        assert sorted(os.listdir(tmp_path)) == ["old.csv"]


def test_a_damaged_own_file_is_refused_and_an_edited_one_reads_without_its_digest(tmp_path):
    log = JointLog.from_arrays(T, Q, TAU, start_ns=7)
    log.write_csv(tmp_path / "log.csv")
    lines = (tmp_path / "log.csv").read_text().split("\n")
    assert lines[4].startswith("0.002,")
    lines[4] = lines[4].replace("0.002", "0.0021", 1)  # one stamp, still increasing
    (tmp_path / "log.csv").write_text("\n".join(lines))
    with pytest.raises(LogError, match=r"log.csv: the content differs from what ndo_pin wrote"):
        read_log(tmp_path / "log.csv")
    lines[0] = lines[0].split(" sha256=")[0]  # edited on purpose: the digest removed
    (tmp_path / "log.csv").write_text("\n".join(lines))
    assert read_log(tmp_path / "log.csv").t[2] == 0.0021
    log.write_parquet(tmp_path / "log.parquet")
    table = pq.read_table(tmp_path / "log.parquet")
    metadata = {**table.schema.metadata, b"ndo_pin.start_ns": b"8"}
    pq.write_table(table.replace_schema_metadata(metadata), tmp_path / "log.parquet")
    with pytest.raises(LogError, match=r"log.parquet: the content differs from what ndo_pin"):
        read_log(tmp_path / "log.parquet")


def test_paths_that_are_not_paths_are_log_errors(log):
    for bad in (5, None, ""):
        with pytest.raises(LogError, match=r"expected the log file as a path"):
            read_log(bad)
        with pytest.raises(LogError, match=r"expected the (log|output) file as a path"):
            JointLog.read_csv(bad) if bad != 5 else log.write_csv(bad)
    with pytest.raises(LogError, match=r"expected the bag as a path"):
        JointLog.read_bag(3.5)


def test_garbage_message_bytes_in_a_bag_are_a_log_error(tmp_path, log):
    import sqlite3

    log.write_bag(tmp_path / "run")
    database = next((tmp_path / "run").glob("*.db3"))
    with sqlite3.connect(database) as connection:
        connection.execute("UPDATE messages SET data = X'0001000000ffffff7f'")
    with pytest.raises(LogError, match=r"run: not a readable ROS bag \(\w+"):
        read_log(tmp_path / "run")


def test_odd_names_and_labels_round_trip_through_every_format(tmp_path):
    labels = ["#x", "", " y ", "a\r\nb"]
    for i, name in enumerate(["a,b", 'q"x', "x\ny", "é", "#a", "a\tb", "dq_x"]):
        log = JointLog.from_arrays(T[:4], Q[:4], TAU[:4], joint_names=[name, "z"], labels=labels)
        for fmt, suffix in (("csv", ".csv"), ("parquet", ".parquet"), ("ros1", ".bag")):
            path = tmp_path / f"{i}{suffix}"
            log.write_bag(path, format=fmt) if fmt == "ros1" else getattr(log, f"write_{fmt}")(path)
            read = read_log(path)
            assert read.joint_names == log.joint_names, (name, fmt)
            np.testing.assert_array_equal(read.q, log.q)
            if fmt != "ros1":  # JointState has no labels
                assert list(read.labels) == labels, (name, fmt)
    with pytest.raises(LogError, match=r"no leading or trailing whitespace, got 'a '"):
        JointLog.from_arrays(T, Q, TAU, joint_names=["a ", "b"])  # read back as 'a'
