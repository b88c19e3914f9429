"""A short run of the observer on the bundled arm, printing what it estimated.

The arm carries an unknown payload at the tip and has joint friction; the NDO sees only q,
q̇ and τ at 1 kHz (``ndo_pin.demo.run_demo``).
"""

from __future__ import annotations

import argparse

from ndo_pin.cli.args import float_between, non_negative_float, positive_float

__all__ = ["add_arguments", "run"]

MIN_DURATION = 0.01  # [s]: the first instant printed
MAX_DURATION = 3600.0  # [s]: an hour of 1 kHz samples is already minutes of computing


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``python -m ndo_pin demo``."""
    parser.add_argument(
        "--duration",
        type=float_between(MIN_DURATION, MAX_DURATION),
        default=2.0,
        help=f"simulated time [s], {MIN_DURATION:g} to {MAX_DURATION:g}",
    )
    parser.add_argument("--gain", type=positive_float, default=50.0, help="the paper's c > 0")
    parser.add_argument(
        "--payload", type=non_negative_float, default=1.0, help="unknown tip payload [kg], >= 0"
    )


def run(args: argparse.Namespace) -> int:
    """Print the estimate next to the truth at a few instants."""
    import numpy as np

    from ndo_pin.demo import run_demo

    result = run_demo(args.duration, gain=args.gain, payload_kg=args.payload)
    print(
        f"NDO on the bundled 3R arm, c = {args.gain:g}, {args.payload:g} kg unknown payload"
        " + joint friction, 1 kHz"
    )
    print("   t [s] | f_dis true [N·m]          | f_hat estimated [N·m]")
    for target in (0.01, 0.1, 0.5, 1.0, args.duration):
        if target > args.duration:
            continue
        k = min(int(np.searchsorted(result.t, target - 1e-9)), len(result.t) - 1)
        true, est = result.f_dis[k], result.f_hat[k]
        print(
            f"  {result.t[k]:6.2f} | {true[0]:7.3f} {true[1]:7.3f} {true[2]:7.3f} |"
            f" {est[0]:7.3f} {est[1]:7.3f} {est[2]:7.3f}"
        )
    late = result.t >= 0.5 * result.t[-1]
    rms_error = np.sqrt(np.mean((result.f_hat - result.f_dis)[late] ** 2, axis=0))
    rms_dis = np.sqrt(np.mean(result.f_dis[late] ** 2, axis=0))
    print(
        f"second half: RMS error {np.array2string(rms_error, precision=3)} N·m"
        f" vs RMS f_dis {np.array2string(rms_dis, precision=3)} N·m"
    )
    return 0
