"""Options of the commands that read robot logs (not a command of its own).

``--column NAME=COLUMN`` maps a default column name (``t``, ``q_<joint>``, ``tau_<joint>``,
…; ``ndo_pin.logs.columns``) to the file's, for a CSV or Parquet file of another layout;
``--time-unit`` says whether its time column is float seconds or integer nanoseconds;
``--package-dir`` gives the folders of a URDF's ``package://`` meshes (``load_model``'s
``package_dirs``), which the meshcat page then draws; ``--drive-gains FILE`` turns a log's
motor currents into torques, τ = k ∘ (i − i₀) (a ``calibrate`` JSON, or an identification
file that holds gains; docs/current.md).
"""

from __future__ import annotations

import argparse

from ndo_pin.cli.args import fail

__all__ = ["add_arguments", "drive_gains", "load_robot", "reader_options", "with_gains"]

TIME_UNITS = ("s", "ns")


def _column(text: str) -> tuple[str, str]:
    ours, sep, theirs = text.partition("=")
    if not sep or not ours.strip() or not theirs.strip():
        raise argparse.ArgumentTypeError(f"expected NAME=COLUMN (e.g. t=stamp), got {text!r}")
    return ours.strip(), theirs.strip()


_column.__name__ = "NAME=COLUMN"


def add_arguments(parser: argparse.ArgumentParser, package_dir: bool = True) -> None:
    """Add --column and --time-unit (and --package-dir unless ``package_dir`` is False)."""
    parser.add_argument(
        "--column",
        type=_column,
        action="append",
        metavar="NAME=COLUMN",
        help="the file's column for a default name, e.g. t=stamp or q_joint1=pos0"
        " (repeat the option; CSV and Parquet)",
    )
    parser.add_argument(
        "--time-unit",
        choices=TIME_UNITS,
        help="the time column's unit: float seconds or integer nanoseconds (default: s)",
    )
    parser.add_argument(
        "--drive-gains",
        metavar="FILE",
        help="drive gains JSON (from calibrate, or an identify file holding them): torque"
        " = k (current - i0) for logs of motor currents (current_<joint>, a UR's actual_current)",
    )
    if package_dir:
        parser.add_argument(
            "--package-dir",
            action="append",
            metavar="DIR",
            help="a folder holding the packages of the URDF's package:// meshes (repeat the"
            " option); every mesh must resolve, and the page draws them",
        )


def reader_options(args: argparse.Namespace) -> dict:
    """``read_log``'s keyword arguments given on the command line (the others keep its
    defaults)."""
    options = {}
    if args.column:
        columns = dict(args.column)
        if len(columns) != len(args.column):
            names = [ours for ours, _ in args.column]
            twice = sorted({n for n in names if names.count(n) > 1})
            fail(f"--column: expected each NAME once, got {twice} more than once")
        options["columns"] = columns
    if args.time_unit is not None:
        options["time_unit"] = args.time_unit
    return options


def load_robot(args: argparse.Namespace):
    """The robot of ``--robot``, its meshes checked against ``--package-dir`` if given."""
    from ndo_pin.models.loading import load_model

    dirs = getattr(args, "package_dir", None)
    return load_model(args.robot) if not dirs else load_model(args.robot, package_dirs=dirs)


def drive_gains(args: argparse.Namespace, fallback=None):
    """The ``DriveGains`` of ``--drive-gains`` (else ``fallback``: an identify file's)."""
    if getattr(args, "drive_gains", None) is None:
        return fallback
    from ndo_pin.errors import NdoError
    from ndo_pin.logs.drive_gains import read_drive_gains

    try:
        return read_drive_gains(args.drive_gains)
    except NdoError as error:
        fail(f"--drive-gains: {error}")


def with_gains(log, gains, path):
    """The log with torques from its currents when gains are given; a log of currents
    without gains, or gains for a log without currents, stop the command."""
    if gains is None:
        if log.tau is None:
            fail(
                f"{path}: the log has motor currents [A] and no torques: pass --drive-gains"
                " FILE (from python -m ndo_pin calibrate), or --identified FILE holding gains"
            )
        return log
    if log.current is None:
        fail(
            f"--drive-gains: {path} has no motor currents (current_<joint> columns) to apply"
            " them to"
        )
    return log.with_drive_gains(gains)
