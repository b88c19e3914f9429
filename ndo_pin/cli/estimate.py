"""Estimate what the model does not know from a robot's joint log (CSV, Parquet or ROS bag).

Reads LOG (default columns t, q_<joint>, dq_<joint>, tau_<joint>; or a bag of
sensor_msgs/JointState), matches its joints to the robot's by name, runs the observer over
every sample and writes into --out: estimate.csv and estimate.parquet (t, f_hat_<joint>),
estimate.png (f_hat per joint over time) and replay.html (the arm replaying the log, f_hat
drawn as a tip force; offline meshcat page). Velocities missing from the log are made from
the positions (Savitzky-Golay). Repeated samples, out-of-order or absurd stamps and
unreadable rows (a truncated last line) and rows with NaN values are dropped and counted
(--no-clean refuses them). Bad input stops before anything is written.

--out may be reused: the command owns the names it writes (estimate.csv, estimate.parquet,
estimate.png, replay.html, contacts.png, contacts.csv) and removes those this run did not
write, so the folder never mixes two runs; other files in it are left alone. The results are written
into a hidden staging folder beside --out and moved in when all are done; an error,
Ctrl-C or SIGTERM removes the staging folder.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import tempfile
from pathlib import Path

from ndo_pin.cli import log_options, residual_options
from ndo_pin.cli.args import fail, planned_output_dir, positive_float
from ndo_pin.cli.gains import OBSERVERS, default_gain
from ndo_pin.cli.staging import publish, signals_held

__all__ = ["add_arguments", "run"]

OUTPUTS = ("estimate.csv", "estimate.parquet", "estimate.png", "replay.html", "contacts.png",
           "contacts.csv")  # fmt: skip
"""Every name the command may write into --out: a rerun removes those it did not write."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``python -m ndo_pin estimate``."""
    required = parser.add_argument_group("required arguments")
    required.add_argument(
        "log", metavar="LOG", help="a .csv, .parquet, .bag, .mcap, .db3 or bag dir"
    )
    required.add_argument(
        "--robot", required=True, metavar="URDF_OR_NAME", help="a URDF path or a robot name"
    )
    required.add_argument("--out", required=True, metavar="DIR", help="folder for the results")
    parser.add_argument("--topic", help="the JointState topic of a bag (default: the only one)")
    parser.add_argument(
        "--observer", choices=sorted(OBSERVERS), default="momentum", help="the observer"
    )
    parser.add_argument(
        "--gain",
        type=positive_float,
        help="K [1/s] of the momentum observer (default 45; 20 with --localize), c of the NDO (50),"
        " ω [rad/s] of smo and fdo (45), r [N·m/s] of kalman (10)",
    )
    parser.add_argument("--friction", metavar="FILE", help="known friction, JSON (JointFriction)")
    parser.add_argument(
        "--clean",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="drop bad rows (NaN or inf values, repeated or out-of-order stamps, unreadable"
        " lines) with a count, as read_log does; --no-clean refuses the log at the first one",
    )
    parser.add_argument(
        "--ignore-extra-joints", action="store_true", help="ignore log joints the robot lacks"
    )
    parser.add_argument("--no-page", action="store_true", help="skip the meshcat page")
    log_options.add_arguments(parser)
    residual_options.add_arguments(parser)


def _friction(path: str | None, nv: int):
    from ndo_pin.errors import NdoError
    from ndo_pin.friction import JointFriction

    if path is None:
        return None
    try:
        data = json.loads(Path(path).read_text(encoding="utf-8"))
        friction = JointFriction.from_dict(data)
    except FileNotFoundError:
        fail(f"--friction: no such file {path}")
    except OSError as error:  # a folder, no permission
        fail(f"--friction: cannot read {path} ({error.strerror})")
    except (json.JSONDecodeError, UnicodeDecodeError) as error:
        fail(f"--friction: {path} is not JSON ({error})")
    except (NdoError, TypeError) as error:
        fail(f"--friction: {path}: {error}")
    if friction.nv != nv:
        fail(f"--friction: {path} describes {friction.nv} joints, the robot has {nv}")
    return friction


def _drawn(args, model):
    """What the page draws: a URDF with its meshes when they resolve (beside it or with
    --package-dir), else the model (its stick figure, or the FR3's meshes for its
    kinematics); a robot name as it is."""
    if not os.path.exists(args.robot) or args.package_dir:
        return args.robot
    import xml.etree.ElementTree as ET

    from ndo_pin.errors import UrdfError
    from ndo_pin.models.meshes import resolve_meshes

    try:
        resolve_meshes(ET.parse(args.robot).getroot(), Path(args.robot), [])
    except (UrdfError, ET.ParseError, OSError):
        return model
    return args.robot


def _write(out: Path, estimate, log, args, model, known, found) -> list[str]:
    """Write every result into a fresh folder next to ``out``, then move them in and remove
    the command's files of an earlier run that this one did not write."""
    from ndo_pin.estimation.figure import estimate_figure

    out.parent.mkdir(parents=True, exist_ok=True)
    staging = None
    try:
        with signals_held():  # a signal between mkdtemp and the assignment would leak it
            staging = Path(tempfile.mkdtemp(prefix=f".{out.name}-", dir=out.parent))
        estimate.write_csv(staging / "estimate.csv")
        estimate.write_parquet(staging / "estimate.parquet")
        contacts = found["contacts"][0] if "contacts" in found else ()
        figure = estimate_figure(estimate, log, told=known, contacts=contacts)
        figure.savefig(staging / "estimate.png", dpi=110)
        if not args.no_page:
            from ndo_pin.viz.log_page import log_page

            contacts = found["contacts"][0] if "contacts" in found else ()
            log_page(_drawn(args, model), log, estimate.f_hat, staging / "replay.html",
                     package_dirs=args.package_dir, contacts=contacts)  # fmt: skip
        residual_options.write_figures(found, estimate, staging)
        return publish(staging, out, OUTPUTS)
    finally:
        if staging is not None:
            with signals_held():
                shutil.rmtree(staging, ignore_errors=True)


def run(args: argparse.Namespace) -> int:
    """Check the inputs, estimate, write the results, print a summary."""
    import warnings

    import numpy as np

    import ndo_pin
    from ndo_pin.logs import LogCleaningWarning, configuration, model_joint_names, read_log
    from ndo_pin.logs.plausibility import warn_torque_units
    from ndo_pin.observers.registry import FAMILY, family_observer

    out = planned_output_dir(args.out, "--out")
    nominal = log_options.load_robot(args)
    friction = _friction(args.friction, nominal.nv)
    model, friction = residual_options.apply_identified(args, nominal, friction)
    gains = log_options.drive_gains(args, residual_options.identified_gains(args, nominal))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", LogCleaningWarning)  # printed below instead
        # Ignored joints are not read at all: a gripper's columns may lack dq or truth.
        joints = model_joint_names(model) if args.ignore_extra_joints else None
        options = log_options.reader_options(args)
        log = read_log(args.log, args.topic, joint_names=joints, clean=args.clean, **options)
    log = log.for_model(model, drop_extra=args.ignore_extra_joints)
    if len(log) < 2:
        fail(f"{args.log}: expected at least two samples, got {len(log)}")
    log = log_options.with_gains(log, gains, args.log)
    if friction is not None:  # a friction law in N·m meets the log's torques: currents?
        warn_torque_units(model, configuration(model, log.q), log.tau, args.log)
    notes = []
    if log.cleaning.dropped:
        notes.append(log.cleaning.summary())
    if log.dq is None:
        log = log.with_velocity_from_positions()
        notes.append("no velocities in the log: made from the positions (Savitzky-Golay 11/2)")
    gain = default_gain(args.observer, args.gain, args.localize)

    def observer():  # a fresh one per run: the baseline's estimate must not share its state
        if args.observer == "momentum":
            return ndo_pin.MomentumObserver(model, gain, friction=friction)
        if args.observer in FAMILY:
            return family_observer(args.observer, model, gain, friction)
        return ndo_pin.NonlinearDisturbanceObserver(model, gain, friction=friction)

    estimate = ndo_pin.estimate(observer(), log)
    baseline = None
    if args.payload_baseline is not None:  # the same observer on the unloaded run
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", LogCleaningWarning)
            base = read_log(args.payload_baseline, args.topic, joint_names=joints, **options)
        base = log_options.with_gains(
            base.for_model(model, drop_extra=args.ignore_extra_joints), gains, args.payload_baseline
        )
        if base.dq is None:
            base = base.with_velocity_from_positions()
        baseline = (base, ndo_pin.estimate(observer(), base))
    found = residual_options.interpret(args, model, log, estimate, baseline)
    known = None
    if log.f_dis is not None and (friction is not None or model is not nominal):
        from ndo_pin.estimation.truth import told_disturbance

        known = told_disturbance(log, model, friction, nominal)  # only for the figure
    written = _write(out, estimate, log, args, model, known, found)

    dt = np.diff(log.t) * 1e3
    print(f"{args.log}: {len(log)} samples of {log.n} joints over {log.duration:.3f} s")
    print(f"  dt [ms]: median {np.median(dt):.3f}, min {dt.min():.3f}, max {dt.max():.3f}")
    for note in notes:
        print(f"  {note}")
    if gains is not None:
        kept = f"; nominal on {', '.join(gains.nominal_joints)}" if gains.nominal_joints else ""
        print(f"  torques from motor currents with drive gains ({gains.source}{kept})")
    label = "momentum observer, K" if args.observer == "momentum" else "NDO, c"
    if args.observer in FAMILY:
        label = f"{FAMILY[args.observer][0].__name__}, {FAMILY[args.observer][3].split()[0]}"
    told = "with the given friction" if friction is not None else "no friction model"
    if args.identified is not None:
        told = "identified model" + (
            " and friction" if args.friction is None else ", given friction"
        )
    print(f"{label} = {gain:g}, {told}: RMS f_hat per joint [N·m]")
    rms = np.sqrt(np.mean(estimate.f_hat**2, axis=0))
    width = max(len(name) for name in log.joint_names)
    for name, value in zip(log.joint_names, rms, strict=True):
        print(f"  {name:<{width}}  {value:8.3f}")
    residual_options.report(found)
    print(f"wrote {', '.join(written)} to {out}")
    return 0
