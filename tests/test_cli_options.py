"""The command line's options: defaults shown and equal to the API's, --version, required
arguments listed as required, column maps and time units, any robot for the study."""

from __future__ import annotations

import argparse
import inspect

import numpy as np
import pytest

import ndo_pin
import ndo_pin.sim as sim
from ndo_pin.cli import build_parser, main
from ndo_pin.cli.identify import column_names
from ndo_pin.identification import identify
from ndo_pin.logs import read_log, record
from ndo_pin.residual import detect_contacts, estimate_payload
from ndo_pin.study import preset


def _commands() -> dict[str, argparse.ArgumentParser]:
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return dict(sub.choices)


def _shown(default) -> list[str]:
    if isinstance(default, list | tuple):
        return [" ".join(map(str, default))]
    return [str(default), f"{default:g}"] if isinstance(default, float) else [str(default)]


def test_every_option_with_a_default_shows_it_in_help():
    missing = []
    for name, parser in _commands().items():
        formatter = parser._get_formatter()
        for action in parser._actions:
            default = action.default
            if not action.option_strings or default in (None, False, argparse.SUPPRESS, []):
                continue
            text = " ".join((formatter._expand_help(action) or "").split())
            if "default" not in text or not any(s in text for s in _shown(default)):
                missing.append(f"{name} {action.option_strings[-1]}: {text!r}")
        assert " ".join(parser.format_help().split())  # renders
    assert missing == []


def test_version_and_required_arguments(capsys):
    with pytest.raises(SystemExit) as stop:
        main(["--version"])
    assert stop.value.code == 0
    assert capsys.readouterr().out.strip() == f"ndo_pin {ndo_pin.__version__}"
    for name, required in {"identify": ("FREE_LOG", "--robot", "--out"),
                           "estimate": ("LOG", "--robot", "--out")}.items():  # fmt: skip
        text = _commands()[name].format_help()
        section = text.split("required arguments:")[1]
        assert all(f"\n  {option}" in section for option in required), section


# (command, option dest) -> (function, parameter): the CLI's default must be the function's,
# through ``convert`` where the option is a negation or names the value differently.
DEFAULTS = {
    ("estimate", "clean"): (read_log, "clean"),
    ("estimate", "payload_start"): (estimate_payload, "start"),
    ("estimate", "payload_delay"): (estimate_payload, "delay"),
    ("estimate", "quiet"): (detect_contacts, "quiet"),
    ("identify", "cutoff"): (identify, "cutoff"),
    ("identify", "velocity_scale"): (identify, "velocity_scale"),
    ("identify", "friction"): (identify, "friction"),
    ("identify", "no_armature"): (identify, "armature"),
    ("identify", "no_inertia"): (identify, "inertia"),
}
NEGATED = {"no_armature", "no_inertia"}
# A new option of estimate that sets a detect_contacts parameter (floor, hysteresis, …)
# belongs in DEFAULTS too.


def _parameter_default(function, parameter):
    signature = inspect.signature(function)
    if parameter in signature.parameters:
        return signature.parameters[parameter].default
    # read_log passes its options on to the readers: their common default then
    from ndo_pin.logs.bag_io import read_bag
    from ndo_pin.logs.csv_io import read_csv
    from ndo_pin.logs.parquet_io import read_parquet

    values = {inspect.signature(r).parameters[parameter].default
              for r in (read_csv, read_parquet, read_bag)}  # fmt: skip
    assert len(values) == 1, values
    return values.pop()


@pytest.mark.parametrize(("command", "dest"), list(DEFAULTS))
def test_the_cli_defaults_are_the_api_defaults(command, dest):
    parser = _commands()[command]
    action = next(a for a in parser._actions if a.dest == dest)
    function, parameter = DEFAULTS[command, dest]
    cli = action.default
    if dest in NEGATED:
        cli = not cli
    if command == "identify" and dest == "friction" and cli == "none":
        cli = None
    assert cli == _parameter_default(function, parameter)


def test_estimate_lag_is_the_payload_delay_of_the_cli_and_the_api(arm3r):
    log = record(sim.simulate(sim.RIPPLE, duration=0.2), arm3r, rate=500.0)
    momentum = ndo_pin.estimate(ndo_pin.MomentumObserver(arm3r, 40.0), log)
    assert momentum.lag == pytest.approx(1.0 / 40.0, rel=1e-15)
    per_joint = ndo_pin.estimate(ndo_pin.MomentumObserver(arm3r, [20.0, 40.0, 40.0]), log)
    assert per_joint.lag == pytest.approx((1 / 20 + 2 / 40) / 3, rel=1e-15)
    ndo = ndo_pin.estimate(ndo_pin.NonlinearDisturbanceObserver(arm3r, 50.0), log)
    assert ndo.lag == 0.0


def test_identify_columns_keep_whole_joint_names():
    ur = ["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint"]
    assert column_names(ur) == (["shoulder_pan", "shoulder_lift", "elbow", "wrist_1"], 15)
    panda = [f"panda_joint{i}" for i in range(1, 8)]
    assert column_names(panda) == ([f"joint{i}" for i in range(1, 8)], 8)
    assert column_names(["shoulder", "elbow"]) == (["shoulder", "elbow"], 10)
    assert column_names(["a_x", "a_x_y"])[0] == ["x", "x_y"]


def test_a_csv_of_another_layout_through_column_and_time_unit(tmp_path, arm3r, capsys):
    log = record(sim.simulate(sim.RIPPLE, duration=0.3), arm3r, rate=500.0)
    stamps = log.stamps_ns
    header = ["stamp"] + [f"{p}{i}" for p in ("pos", "vel", "eff") for i in range(3)]
    rows = np.column_stack([stamps, log.q, log.dq, log.tau])
    lines = [",".join(header)] + [
        ",".join([str(int(r[0]))] + [repr(float(v)) for v in r[1:]]) for r in rows
    ]
    (tmp_path / "driver.csv").write_text("\n".join(lines) + "\n")
    pairs = (("q", "pos"), ("dq", "vel"), ("tau", "eff"))
    mapping = ["t=stamp"] + [f"{p}_joint{i + 1}={f}{i}" for p, f in pairs for i in range(3)]
    argv = ["estimate", str(tmp_path / "driver.csv"), "--robot", "ARM3R", "--no-page"]
    for item in mapping:
        argv += ["--column", item]
    assert main([*argv, "--time-unit", "ns", "--out", str(tmp_path / "o")]) == 0
    assert f"{len(log)} samples of 3 joints over {log.duration:.3f} s" in capsys.readouterr().out
    assert main([*argv, "--column", "t=pos0", "--out", str(tmp_path / "x")]) == 2
    assert "expected each NAME once, got ['t']" in capsys.readouterr().err


def test_a_bad_column_option_is_one_line(capsys):
    with pytest.raises(SystemExit) as stop:
        main(["estimate", "x.csv", "--robot", "arm3r", "--out", "o", "--column", "t"])
    assert stop.value.code == 2
    assert "expected NAME=COLUMN (e.g. t=stamp), got 't'" in capsys.readouterr().err


def test_the_study_takes_any_robot_name_or_urdf(tmp_path, capsys):
    ur5 = preset("UR5")
    assert ur5.name == "ur5" and ur5.payload_frame == "tool0"
    assert len(ur5.base.ripples[0].amplitude) == 6
    assert preset("Panda").fingerprint() == preset("panda").fingerprint()
    status = main(["study", "--robot", "ur55", "--samples", "1", "--out", str(tmp_path / "s")])
    assert status == 2 and "did you mean 'ur5'" in capsys.readouterr().err
    assert not (tmp_path / "s").exists()


def test_package_dir_resolves_the_urdf_meshes_for_the_page(tmp_path, capsys):
    from test_one_joint import PENDULUM

    visual = """<visual><geometry><mesh filename="package://pend/meshes/rod.obj"/></geometry>
    </visual></link>"""
    text = PENDULUM.replace("</inertial>\n  </link>", "</inertial>" + visual, 1)
    (tmp_path / "pendulum.urdf").write_text(text)
    meshes = tmp_path / "share" / "pend" / "meshes"
    meshes.mkdir(parents=True)
    (meshes / "rod.obj").write_text("v 0 0 0\nv 0.02 0 0\nv 0 0 -0.5\nf 1 2 3\n")
    urdf = str(tmp_path / "pendulum.urdf")
    scenario = sim.Scenario(name="pendulum", robot=urdf)
    record(sim.simulate(scenario, duration=0.3), urdf, rate=500.0).write_csv(tmp_path / "p.csv")
    argv = ["estimate", str(tmp_path / "p.csv"), "--robot", urdf]
    share = str(tmp_path / "share")
    assert main([*argv, "--package-dir", share, "--out", str(tmp_path / "o")]) == 0
    from test_viz_scene import _page_commands

    page = _page_commands((tmp_path / "o" / "replay.html").read_text())
    drawn = {c["path"] for c in page if c["type"] == "set_object"}
    assert "/meshcat/arm/visuals/arm_0" in drawn  # the URDF's mesh, not the stick figure
    assert main([*argv, "--package-dir", str(tmp_path), "--out", str(tmp_path / "x")]) == 2
    assert "expected every mesh to resolve with package_dirs" in capsys.readouterr().err
