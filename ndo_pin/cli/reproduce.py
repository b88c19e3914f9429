"""The paper's simulations, figures and metrics, written into --out.

Runs both cases of the paper's Section 4 without and with the NDO and the payload sweep,
prints the table of the README and writes metrics.json, the figures (``--format``,
``--dpi``), the observer comparison and one meshcat page per case into ``--out``
(``ndo_pin.reproduction``).
"""

from __future__ import annotations

import argparse

from ndo_pin.cli.args import fail, int_between, output_dir, positive_float

__all__ = ["add_arguments", "run"]

FORMATS = ("png", "pdf", "svg")  # = ndo_pin.reproduction.FIGURE_FORMATS (tested)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``python -m ndo_pin reproduce``."""
    parser.add_argument("--out", default="ndo-out", help="output folder (default: ndo-out/)")
    parser.add_argument(
        "--duration",
        type=positive_float,
        default=None,
        help="simulated seconds per run, at least 1.5 (default 10)",
    )
    parser.add_argument(
        "--jobs",
        type=int_between(1, 256),
        default=1,
        help="worker processes for the payload sweep",
    )
    parser.add_argument("--format", choices=FORMATS, default="png", help="figure file type")
    parser.add_argument("--dpi", type=int_between(1, 1200), default=110, help="figure resolution")
    parser.add_argument("--no-figures", action="store_true", help="write metrics.json only")
    parser.add_argument(
        "--no-viewer", action="store_true", help="skip the meshcat HTML page of each case"
    )


def run(args: argparse.Namespace) -> int:
    """Check the options and the folder, run everything, print the table."""
    from concurrent.futures import ProcessPoolExecutor

    from ndo_pin.errors import InvalidInputError
    from ndo_pin.reproduction import (
        FigureFormat,
        check_duration,
        compared_observers,
        format_table,
        reproduce,
        standard_writers,
    )

    try:
        duration = check_duration(args.duration)
    except InvalidInputError as exc:
        fail(f"--duration: {exc}")
    style = FigureFormat(args.format, args.dpi).checked()
    out = output_dir(args.out, "--out")
    extras = [] if args.no_figures else standard_writers(not args.no_viewer, style)
    options = {"figures": not args.no_figures, "extras": extras, "style": style}
    if extras:  # the comparison figure reads the other observers from the runs without NDO
        options["observers"] = compared_observers()
    if args.jobs > 1:
        with ProcessPoolExecutor(max_workers=args.jobs) as pool:
            result = reproduce(out, duration, executor=pool, **options)
    else:
        result = reproduce(out, duration, **options)
    print(format_table(result.cases, result.sweep))
    print(f"\nwrote {len(result.files)} files to {result.out_dir}/ in {result.elapsed_s:.1f} s")
    return 0
