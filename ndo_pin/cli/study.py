"""A robustness study: N seeded samples of model error, friction, payload, noise, ripple.

Runs every sample through the engine with each observer (the paper's NDO, the momentum
observer, a second-order DOB), with and without compensation, and writes one row per sample
× observer to --out as study.parquet and study.csv, with the figure study.png; parts land
in --out/parts as chunks finish, so rerunning into the same folder resumes. --scheduler
serial | processes | local (a Dask LocalCluster here) | tcp://HOST:8786 (a Dask cluster)
(ndo_pin.study).
"""

from __future__ import annotations

import argparse

from ndo_pin.cli.args import int_between, output_dir

__all__ = ["add_arguments", "run"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``python -m ndo_pin study``."""
    parser.add_argument(
        "--samples", type=int_between(1, 10**6), default=200, help="samples to draw"
    )
    parser.add_argument("--out", default="study-out", help="the study's folder, resumed if present")
    parser.add_argument(
        "--robot",
        default="arm3r",
        metavar="URDF_OR_NAME",
        help="the arm3r and panda studies, or any URDF path or robot name (its study: the"
        " panda study's ranges on that robot)",
    )
    parser.add_argument(
        "--scheduler",
        default="serial",
        help="serial, processes, local (Dask LocalCluster) or a Dask address",
    )
    parser.add_argument(
        "--workers", type=int_between(1, 1024), default=2, help="for processes/local"
    )
    parser.add_argument(
        "--chunk-size", type=int_between(1, 10**5), default=10, help="samples per task"
    )
    parser.add_argument(
        "--seed", type=int_between(0, 2**63 - 1), default=0, help="seed of every draw"
    )
    parser.add_argument("--no-figure", action="store_true", help="skip study.png")


def run(args: argparse.Namespace) -> int:
    """Check the scheduler and the folder, run the study, print its headline numbers."""
    from ndo_pin.study import preset, run_study, summarize
    from ndo_pin.study.execution import check_scheduler

    check_scheduler(args.scheduler)  # a missing Dask is one line and exit 2, before any work
    spec = preset(args.robot, args.seed)  # an unknown robot stops before --out is made
    out = output_dir(args.out, "--out")
    result = run_study(
        spec,
        args.samples,
        out,
        args.scheduler,
        chunk_size=args.chunk_size,
        workers=args.workers,
        figure=not args.no_figure,
    )
    print(
        f"{'observer':16} {'kept ≥' + format(spec.improvement_target, 'g') + 'x':>9}"
        f" {'median gain':>12} {'p10 gain':>9} {'est. err/RMS':>13} {'settling [s]':>13}"
        f" {'diverged':>9}"
    )
    for label, s in summarize(result.table, spec.improvement_target).items():
        print(
            f"{label:16} {s['kept_share']:9.1%} {s['improvement_median']:11.1f}x"
            f" {s['improvement_p10']:8.1f}x {s['estimation_relative_median']:13.3f}"
            f" {s['settling_median_s']:13.3f} {s['diverged']:9d}"
        )
    print(
        f"\n{args.samples} samples ({result.computed} run now) × {len(spec.observers)} observers"
        f" -> {result.out_dir}/ in {result.elapsed_s:.1f} s"
    )
    return 0
