"""Identify a robot's inertial parameters, rotor inertia and friction from free-motion logs.

Reads one or more logs of the robot moving without contact (CSV, Parquet or ROS bag,
``JointLog``'s readers), fits ``ndo_pin.identify`` and writes the result as readable JSON
(``--out``), to pass to ``estimate --identified``. Prints the RMS torque error per joint
of the URDF and of the identified model, on the fitting logs and on held-out ``--validate``
logs, and what the data could not tell.
"""

from __future__ import annotations

import argparse

from ndo_pin.cli import log_options
from ndo_pin.cli.args import fail, output_file, positive_float

__all__ = ["add_arguments", "column_names", "run"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``python -m ndo_pin identify``."""
    # required ones are checked in run (one message each, and the registry parses bare names)
    required = parser.add_argument_group("required arguments")
    required.add_argument("logs", nargs="*", metavar="FREE_LOG", help="free-motion log files")
    required.add_argument("--robot", help="URDF path or robot name (e.g. panda_arm)")
    required.add_argument("--out", help="the JSON file to write")
    parser.add_argument("--validate", nargs="+", default=[], metavar="LOG", help="held-out logs")
    parser.add_argument("--topic", default=None, help="JointState topic of a bag")
    parser.add_argument(
        "--friction",
        default="coulomb_viscous_offset",
        help="friction terms joined by '_' from viscous, coulomb, offset, or 'none'",
    )
    parser.add_argument(
        "--velocity-scale",
        type=positive_float,
        default=None,
        help="v_s of the Coulomb term tanh(dq/v_s) [rad/s] (default: chosen from the data)",
    )
    parser.add_argument(
        "--cutoff",
        type=positive_float,
        default=10.0,
        help="zero-phase low-pass cut-off of the velocities [Hz] (default 10)",
    )
    parser.add_argument("--no-armature", action="store_true", help="keep the URDF's armature")
    parser.add_argument("--no-inertia", action="store_true", help="keep the URDF's inertias")
    log_options.add_arguments(parser, package_dir=False)


def column_names(joint_names) -> tuple[list[str], int]:
    """The table's column headings and width: the joint names without the parts all of them
    share (``panda_joint1`` … → ``joint1`` …, ``shoulder_pan_joint`` … → ``shoulder_pan`` …),
    cut at underscores only, never inside a word; every column as wide as the longest."""
    parts = [name.split("_") for name in joint_names]
    head = 0
    while all(len(p) > head + 1 and p[head] == parts[0][head] for p in parts):
        head += 1
    tail = 0
    while all(len(p) > head + tail + 1 and p[-tail - 1] == parts[0][-tail - 1] for p in parts):
        tail += 1
    short = ["_".join(p[head : len(p) - tail]) for p in parts]
    if len(set(short)) < len(short):  # cutting would merge two joints
        short = list(joint_names)
    return short, max(8, 2 + max(map(len, short), default=0))


def _row(label: str, values, width: int = 8) -> str:
    return f"  {label:<22}" + "".join(f"{v:{width}.3f}" for v in values)


def run(args: argparse.Namespace) -> int:
    """Fit, print the report, write the JSON."""
    from ndo_pin.identification import identify
    from ndo_pin.logs import read_log

    if not args.logs:
        fail("expected at least one FREE_LOG file of free motion")
    if args.robot is None:
        fail("--robot: expected a URDF path or a robot name (e.g. panda_arm)")
    if args.out is None:
        fail("--out: expected the JSON file to write (e.g. identified.json)")
    out = output_file(args.out, "--out")
    friction = None if args.friction == "none" else args.friction
    options = log_options.reader_options(args)
    gains = log_options.drive_gains(args)
    logs = [read_log(p, args.topic, **options) for p in args.logs]
    validate = [read_log(p, args.topic, **options) for p in args.validate]
    for path, log in zip([*args.logs, *args.validate], [*logs, *validate], strict=True):
        log_options.with_gains(log, gains, path)  # stops on currents without gains
    found = identify(
        args.robot,
        logs,
        friction=friction,
        armature=not args.no_armature,
        inertia=not args.no_inertia,
        validate=validate,
        velocity_scale=args.velocity_scale,
        cutoff=args.cutoff,
        drive_gains=gains,
    )
    found.save(out)
    report = found.report
    print(f"identified {args.robot} from {len(logs)} log(s), {report.samples} samples")
    if gains is not None:
        print(
            f"  torques from motor currents with the drive gains of {args.drive_gains}"
            " (kept in --out)"
        )
    short, width = column_names(report.joint_names)
    print(f"  {'RMS torque error [N·m]':<22}" + "".join(f"{n:>{width}}" for n in short))
    print(_row("fit, URDF", report.rms_fit_nominal, width))
    print(_row("fit, identified", report.rms_fit, width))
    if report.rms_validate is not None:
        print(_row("held out, URDF", report.rms_validate_nominal, width))
        print(_row("held out, identified", report.rms_validate, width))
    print(
        f"  {report.rank} base parameters of {report.parameters}, condition number"
        f" {report.condition_number:.3g}; {len(report.unexcited)} not fixed by the data"
        " (kept near the URDF)"
    )
    for problem in report.warnings:  # the logs do not support the fit: say so in the table
        print(f"  NOT SUPPORTED BY THE DATA: {problem}")
    if found.friction is not None:
        print(_row("Coulomb [N·m]", found.friction.coulomb, width))
        print(f"    v_s = {report.velocity_scale:.4g} rad/s ({report.velocity_scale_source})")
        print(_row("viscous [N·m·s/rad]", found.friction.viscous, width))
        print(_row("offset [N·m]", found.friction.offset, width))
    print(_row("armature [kg·m²]", found.model.armature, width))
    print(f"wrote {out}")
    return 0
