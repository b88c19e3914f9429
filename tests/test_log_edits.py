"""CSV logs of ndo_pin's own, edited (issue 26 item 4): reordered columns are the same log; rows
removed, a NaN, a changed value or a cut read with a ``LogEditWarning`` saying what changed;
``estimate --clean`` runs on such a file."""

from __future__ import annotations

import csv
import io
import re
import warnings

import numpy as np
import pytest

import ndo_pin.sim as sim
from ndo_pin.cli import main
from ndo_pin.logs import JointLog, LogEditWarning, read_log, record


@pytest.fixture(scope="module")
def written(tmp_path_factory, arm3r):
    """(the file's lines, the log): a recorded arm3r log (t, q, dq, tau, f_ext, f_dis)."""
    log = record(sim.simulate(sim.FRICTION_PAYLOAD, duration=0.3), arm3r, rate=500.0)
    path = tmp_path_factory.mktemp("edits") / "arm.csv"
    log.write_csv(path)
    return path.read_text(encoding="utf-8").split("\n"), log


def _write(tmp_path, lines: list[str], name: str = "edited.csv"):
    path = tmp_path / name
    path.write_text("\n".join(lines), encoding="utf-8")
    return path


def _quiet_read(path) -> JointLog:
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # not one warning
        return read_log(path)


def _by_joint(log: JointLog) -> dict[str, np.ndarray]:
    return {f"{p}_{j}": getattr(log, p)[:, i] for p in ("q", "dq", "tau", "f_ext", "f_dis")
            for i, j in enumerate(log.joint_names)}  # fmt: skip


def test_reordered_columns_are_the_same_log(written, tmp_path):
    lines, log = written
    rows = list(csv.reader(lines[1:-1]))  # the header and every row, without the comment
    order = np.random.default_rng(3).permutation(len(rows[0]))  # joints change order too
    text = io.StringIO()
    csv.writer(text, lineterminator="\n").writerows([[row[i] for i in order] for row in rows])
    path = _write(tmp_path, [lines[0], *text.getvalue().split("\n")])
    again = _quiet_read(path)
    assert again.joint_names != log.joint_names  # the file's order: here another one
    np.testing.assert_array_equal(again.t, log.t)
    for name, column in _by_joint(log).items():
        np.testing.assert_array_equal(_by_joint(again)[name], column, err_msg=name)
    assert again.start_ns == log.start_ns


def test_rows_removed_warn_with_the_count(written, tmp_path):
    lines, log = written
    path = _write(tmp_path, [*lines[:10], *lines[13:]])  # rows 8-10 of the file's data
    with pytest.warns(LogEditWarning, match=rf"3 of the {len(log)} rows ndo_pin wrote are missing"):
        assert len(read_log(path)) == len(log) - 3


def test_a_nan_warns_naming_its_column_and_the_row_is_cleaned(written, tmp_path):
    lines, log = written
    fields = lines[7].split(",")
    header = lines[1].split(",")
    fields[header.index("tau_joint2")] = "nan"
    path = _write(tmp_path, [*lines[:7], ",".join(fields), *lines[8:]])
    differs = r"values differ from what ndo_pin wrote in tau_joint2;"
    with pytest.warns(LogEditWarning, match=differs):
        read = read_log(path)
    assert len(read) == len(log) - 1 and read.cleaning.dropped == 1


def test_changed_values_warn_naming_the_columns(written, tmp_path):
    lines, _ = written
    header = lines[1].split(",")
    fields = lines[20].split(",")
    for name in ("q_joint1", "f_ext_joint3"):
        fields[header.index(name)] = repr(float(fields[header.index(name)]) + 1e-6)
    path = _write(tmp_path, [*lines[:20], ",".join(fields), *lines[21:]])
    with pytest.warns(
        LogEditWarning, match=r"edited.csv: values differ from what ndo_pin wrote in f_ext_joint3,"
        r" q_joint1; read as it is now"
    ):  # fmt: skip
        read_log(path)


def test_a_file_cut_short_warns_naming_the_rows_missing(written, tmp_path):
    lines, log = written
    text = "\n".join(lines)
    cut = text.index(lines[101]) + len(lines[101]) // 2  # inside data row 100
    path = tmp_path / "cut.csv"
    path.write_text(text[:cut], encoding="utf-8")
    with pytest.warns(LogEditWarning) as caught:
        read = read_log(path)
    message = str(caught[0].message)
    assert re.search(
        rf"cut.csv: the file is cut short: 99 of the {len(log)} rows ndo_pin wrote are complete,"
        rf" rows 100–{len(log)} missing \(line 102: expected \d+ fields",
        message,
    ), message
    assert len(read) == 99


def test_a_file_cut_at_a_line_break_names_the_rows_missing_from_its_end(written, tmp_path):
    lines, log = written
    path = _write(tmp_path, [*lines[:52], ""], "head.csv")  # `head -n 52`: 50 data rows
    with pytest.warns(LogEditWarning) as caught:
        assert len(read_log(path)) == 50
    last, end = float(log.t[49]), float(log.t[-1])
    assert (
        f"head.csv: {len(log) - 50} of the {len(log)} rows ndo_pin wrote are missing: the file"
        f" ends at t = {last!r} s, ndo_pin's last row was at t = {end!r} s (cut short? then"
        f" rows 51–{len(log)} are missing)"
    ) in str(caught[0].message)


def test_estimate_clean_runs_on_an_edited_file(written, tmp_path, capsys):
    lines, log = written
    fields = lines[30].split(",")
    fields[3] = "nan"
    path = _write(tmp_path, [*lines[:10], *lines[12:30], ",".join(fields), *lines[31:]])
    out = tmp_path / "out"
    status = main(["estimate", str(path), "--robot", "arm3r", "--clean", "--no-page", "--out",
                   str(out)])  # fmt: skip
    captured = capsys.readouterr()
    assert status == 0, captured.err
    assert f"{len(log) - 3} samples of 3 joints" in captured.out
    assert "rows ndo_pin wrote are missing" in captured.out + captured.err
    assert (out / "estimate.csv").exists()
