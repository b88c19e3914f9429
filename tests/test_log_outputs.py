"""What an estimate on a log produces: its files, its figure, its meshcat page; read_log."""

from __future__ import annotations

import json

import numpy as np
import pinocchio as pin
import pyarrow.parquet as pq
import pytest

import ndo_pin
import ndo_pin.sim as sim
from ndo_pin.errors import LogError, LogNotFoundError
from ndo_pin.estimation.figure import estimate_figure
from ndo_pin.logs import read_log, record
from ndo_pin.viz.log_page import log_page, tip_frame


@pytest.fixture(scope="module")
def arm_log(arm3r):
    return record(sim.simulate(sim.FRICTION_PAYLOAD, duration=0.6), arm3r, rate=500.0)


def test_read_log_picks_the_reader_by_path(arm_log, tmp_path):
    arm_log.write_csv(tmp_path / "a.csv")
    arm_log.write_parquet(tmp_path / "a.parquet")
    arm_log.write_bag(tmp_path / "bag", format="mcap")
    for name in ("a.csv", "a.parquet", "bag"):
        np.testing.assert_array_equal(read_log(tmp_path / name).q, arm_log.q)
    (tmp_path / "a.txt").write_text("t\n")
    with pytest.raises(LogError, match=r"unknown log format '.txt'"):
        read_log(tmp_path / "a.txt")
    with pytest.raises(LogNotFoundError, match="no such log file"):
        read_log(tmp_path / "none.csv")


def test_estimate_files_figure_and_page(arm_log, arm3r, tmp_path):
    estimate = ndo_pin.estimate(ndo_pin.MomentumObserver(arm3r, 30.0), arm_log)
    estimate.write_csv(tmp_path / "e.csv")
    first, header = (tmp_path / "e.csv").read_text().splitlines()[:2]
    assert json.loads(first.removeprefix("# ndo_pin Estimate "))["observer"] == "MomentumObserver"
    assert header == "t,f_hat_joint1,f_hat_joint2,f_hat_joint3"
    rows = np.loadtxt(tmp_path / "e.csv", delimiter=",", skiprows=2)
    np.testing.assert_array_equal(rows[:, 1:], estimate.f_hat)  # exact decimals
    estimate.write_parquet(tmp_path / "e.parquet")
    table = pq.read_table(tmp_path / "e.parquet")
    np.testing.assert_array_equal(table.column("f_hat_joint2").to_numpy(), estimate.f_hat[:, 1])
    fig = estimate_figure(estimate, arm_log)
    assert len(fig.axes) == 3 and len(fig.axes[0].lines) == 2  # f_dis and f̂ (no contacts)
    page = log_page("arm3r", arm_log, estimate.f_hat, tmp_path / "page.html", fps=10.0)
    text = page.read_text()
    assert "f̂ as a tip force" in text and len(text) > 100_000
    assert tip_frame(arm3r) == "tip"


def test_the_tip_is_on_the_end_joint_when_sensor_links_come_last(tmp_path):
    """franky's FR3 URDF lists accelerometer links of links 0–5 after link8: the last body
    frame sits on the base, the tip is link8 (a Panda with free fingers keeps its hand TCP)."""
    links = "".join(f'<link name="l{i}"/>' for i in range(4)) + '<link name="base_sensor"/>'
    joints = "".join(
        f'<joint name="j{i}" type="revolute"><parent link="l{i - 1}"/><child link="l{i}"/>'
        '<axis xyz="0 0 1"/><origin xyz="0 0 0.3"/><limit lower="-1" upper="1" effort="1"'
        ' velocity="1"/></joint>'
        for i in range(1, 4)
    )
    sensor = '<joint name="s" type="fixed"><parent link="l0"/><child link="base_sensor"/></joint>'
    path = tmp_path / "arm.urdf"
    path.write_text(f'<robot name="arm">{links}{joints}{sensor}</robot>', encoding="utf-8")
    model = pin.buildModelFromUrdf(str(path))
    assert [f.name for f in model.frames if f.type == pin.FrameType.BODY][-1] == "base_sensor"
    assert tip_frame(model) == "l3"
    assert tip_frame(ndo_pin.load_model("panda")) == "panda_hand_tcp"
    assert tip_frame(ndo_pin.load_model("ur5")) == "tool0"
