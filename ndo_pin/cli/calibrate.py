"""Calibrate a current-driven arm's drive gains (N·m/A) from an unloaded and a loaded run.

Reads UNLOADED and LOADED, two runs of the same trajectory with motor currents (a ur_rtde
CSV recording as it is written, or current_<joint> columns), the second carrying a load of
known --mass at --frame; aligns them in time, fits the torque constant k of every joint the
load excites (ndo_pin.calibrate_drive_gains) and writes them as JSON (--out), to pass to
estimate and identify as --drive-gains. Joints the load does not excite keep the nominal
gain (--nominal FILE, a gains JSON, or --nominal-k K ...), and the table says which.
"""

from __future__ import annotations

import argparse

from ndo_pin.cli import log_options
from ndo_pin.cli.args import fail, output_file, positive_float

__all__ = ["add_arguments", "run"]


def _float(text: str) -> float:
    import math

    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return value


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``python -m ndo_pin calibrate``."""
    required = parser.add_argument_group("required arguments")
    required.add_argument("unloaded", metavar="UNLOADED", help="the run without the load")
    required.add_argument("loaded", metavar="LOADED", help="the same trajectory with the load")
    required.add_argument("--robot", required=True, metavar="URDF_OR_NAME", help="the robot")
    required.add_argument(
        "--mass", required=True, type=positive_float, metavar="KG", help="the load's mass [kg]"
    )
    required.add_argument("--frame", required=True, help="the frame the load is fixed to")
    required.add_argument("--out", required=True, metavar="FILE", help="the gains JSON to write")
    parser.add_argument(
        "--com",
        nargs=3,
        type=_float,
        metavar=("X", "Y", "Z"),
        help="the load's centre of mass in the frame's axes [m] (default: estimated)",
    )
    nominal = parser.add_mutually_exclusive_group()
    nominal.add_argument("--nominal", metavar="FILE", help="nominal gains, a gains JSON")
    nominal.add_argument(
        "--nominal-k",
        nargs="+",
        type=positive_float,
        metavar="K",
        help="nominal gains [N·m/A], one per joint in the robot's order",
    )
    parser.add_argument(
        "--cutoff",
        type=positive_float,
        default=10.0,
        help="zero-phase low-pass of velocities and currents [Hz]",
    )
    log_options.add_arguments(parser, package_dir=False)


def run(args: argparse.Namespace) -> int:
    """Calibrate, print the table, write the JSON."""
    import warnings

    from ndo_pin.errors import NdoError
    from ndo_pin.logs import LogCleaningWarning, model_joint_names, read_log
    from ndo_pin.logs.drive_gains import DriveGains, read_drive_gains
    from ndo_pin.models.loading import load_model
    from ndo_pin.residual import calibrate_drive_gains

    out = output_file(args.out, "--out")
    model = load_model(args.robot)
    if not model.existFrame(args.frame):
        fail(f"--frame: the robot has no frame {args.frame!r}")
    names = model_joint_names(model)
    nominal = None
    if args.nominal is not None:
        try:
            nominal = read_drive_gains(args.nominal)
        except NdoError as error:
            fail(f"--nominal: {error}")
    elif args.nominal_k is not None:
        if len(args.nominal_k) not in (1, len(names)):
            count = len(args.nominal_k)
            fail(f"--nominal-k: expected {len(names)} gains (one per joint), got {count}")
        nominal = DriveGains.from_nominal(names, args.nominal_k)
    options = log_options.reader_options(args)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", LogCleaningWarning)
        runs = [read_log(path, **options) for path in (args.unloaded, args.loaded)]
    for path, log in zip((args.unloaded, args.loaded), runs, strict=True):
        if log.current is None:
            fail(f"{path}: expected motor currents (current_<joint>, or an RTDE actual_current)")
    gains = calibrate_drive_gains(
        model, *runs, mass=args.mass, frame=args.frame, com=args.com, nominal=nominal,
        cutoff=args.cutoff,
    )  # fmt: skip
    gains.save(out)
    print(
        f"drive gains of {args.robot} from {args.loaded} ({args.mass:g} kg at {args.frame})"
        f" against {args.unloaded}"
    )
    width = max(len(name) for name in names)
    print(f"  {'joint':<{width}}  {'nominal':>8}  {'k [N·m/A]':>10}  {'± σ':>7}  {'change':>7}")
    for j, name in enumerate(gains.joint_names):
        row = f"  {name:<{width}}  " + ("" if gains.nominal is None else f"{gains.nominal[j]:8.4f}")
        row = f"{row:<{width + 12}}  {gains.k[j]:10.4f}  "
        if not gains.calibrated[j]:
            print(row + "not excited by the load: nominal kept")
            continue
        change = (
            "" if gains.nominal is None else f"{100 * (gains.k[j] / gains.nominal[j] - 1):+6.2f}%"
        )
        print(row + f"{gains.k_std[j]:7.4f}  {change:>7}")
    com = ", ".join(f"{100 * c:.2f}" for c in gains.load_com)
    if args.com is None:
        std = ", ".join(f"{100 * c:.2f}" for c in gains.load_com_std)
        print(f"  load COM estimated with the gains: ({com}) ± ({std}) cm")
    else:
        print(f"  load COM given: ({com}) cm")
    print(f"wrote {out}")
    return 0
