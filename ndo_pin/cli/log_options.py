"""Options of the commands that read robot logs (not a command of its own).

``--column NAME=COLUMN`` maps a default column name (``t``, ``q_<joint>``, ``tau_<joint>``,
…; ``ndo_pin.logs.columns``) to the file's, for a CSV or Parquet file of another layout;
``--time-unit`` says whether its time column is float seconds or integer nanoseconds;
``--package-dir`` gives the folders of a URDF's ``package://`` meshes (``load_model``'s
``package_dirs``), which the meshcat page then draws.
"""

from __future__ import annotations

import argparse

from ndo_pin.cli.args import fail

__all__ = ["add_arguments", "load_robot", "reader_options"]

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
