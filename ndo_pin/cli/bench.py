"""Microseconds per observer update against Pinocchio's ABA: where timing claims come from.

Every row is measured in one run on one machine; the ratios are the numbers to quote
(``ndo_pin.bench.updates``). Then one 10 s closed-loop case, the engine against the loop
before it (``ndo_pin.bench.engine``), certify / design_gain times
(``ndo_pin.bench.certify``), ``estimate`` on a 10⁶-sample Panda log against the update
loop (``ndo_pin.bench.batch``), contact localization per sample and per event
(``ndo_pin.bench.contact``), the per-cycle cost of the live callback against franky-sim
(``ndo_pin.bench.live``; skipped with a note where franky is not installed) and with the
contact tracker in it while franky-sim pushes the arm (``ndo_pin.bench.live_localize``), and the six
observers' costs in ABA calls (``ndo_pin.bench.observers``).
``--only SECTION`` runs one section.
"""

from __future__ import annotations

import argparse

from ndo_pin.cli.args import fail, float_between, int_between

__all__ = ["DEFAULT_MODELS", "add_arguments", "run"]

DEFAULT_MODELS = ("arm3r", "ur5", "panda", "talos")
SECTIONS = ("updates", "engine", "certify", "batch", "contact", "live", "live-localize",
            "observers")  # fmt: skip


def _batch_samples(text: str) -> int:
    """0 (skip) or from 2 samples on: estimate needs two (checked before any timing)."""
    value = int_between(0, 10**8)(text)
    if value == 1:
        raise argparse.ArgumentTypeError(
            f"expected 0 (skip) or an integer from 2 to 10^8, got {text!r}"
        )
    return value


_batch_samples.__name__ = "integer"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``python -m ndo_pin bench``."""
    parser.add_argument(
        "--models",
        nargs="+",
        default=list(DEFAULT_MODELS),
        help="anything load_model takes: bundled or example-robot-data names, URDF paths",
    )
    parser.add_argument(
        "--number", type=int_between(1, 10**7), default=2000, help="calls per batch"
    )
    parser.add_argument(
        "--repeat", type=int_between(1, 1000), default=7, help="batches; the best is kept"
    )
    parser.add_argument(
        "--engine-runs",
        type=int_between(0, 100),
        default=3,
        help="timed 10 s closed-loop runs of the engine and of the loop before it (0: skip)",
    )
    parser.add_argument(
        "--certify-runs",
        type=int_between(0, 100),
        default=1,
        help="timed certify calls per model, and one design_gain (0: skip; about 30 s)",
    )
    parser.add_argument(
        "--batch-samples",
        type=_batch_samples,
        default=10**6,
        help="samples of the Panda log for estimate vs the update loop (0: skip; ~40 s)",
    )
    parser.add_argument(
        "--contact-events",
        type=int_between(0, 10000),
        default=20,
        help="synthetic push events for the contact localization's costs (0: skip; ~15 s)",
    )
    parser.add_argument(
        "--live-duration",
        type=float_between(0.0, 3600.0),
        default=60.0,
        help="seconds of franky-sim for the live callback's costs (0: skip; needs franky)",
    )
    parser.add_argument("--only", choices=SECTIONS, help="run this section alone")


def run(args: argparse.Namespace) -> int:
    """Load every model first (a bad name fails before any timing), then print the table."""
    from ndo_pin.bench import bench_model, format_table
    from ndo_pin.errors import NdoError
    from ndo_pin.models.loading import load_model

    if args.only == "live":
        return _live(args.live_duration or 60.0)
    if args.only == "live-localize":
        return _live(0.0, localize=True)
    only = args.only
    models = {}
    for name in args.models:
        try:
            models[name] = load_model(name)
        except NdoError as exc:
            fail(f"--models: {exc}")
    if only in (None, "updates"):
        rows = [bench_model(name, args.number, args.repeat, model=m) for name, m in models.items()]
        print(format_table(rows))
    if only in (None, "observers"):
        from ndo_pin.bench.observers import bench_observers, format_observers

        print()
        costs = [bench_observers(m, name, args.number, args.repeat) for name, m in models.items()]
        print(format_observers(costs))
    if args.engine_runs and only in (None, "engine"):
        from ndo_pin.bench import bench_engine, format_engine

        print()
        print(format_engine(bench_engine(10.0, args.engine_runs)))
    if args.certify_runs and only in (None, "certify"):
        from ndo_pin.bench import bench_certify, format_certify

        print()
        print(format_certify(bench_certify(repeat=args.certify_runs)))
    if args.batch_samples and only in (None, "batch"):
        from ndo_pin.bench import bench_batch, format_batch

        print()
        print(format_batch(bench_batch(args.batch_samples)))
    if args.contact_events and only in (None, "contact"):
        from ndo_pin.bench.contact import bench_contact, format_contact

        print()
        print(format_contact(bench_contact(args.contact_events)))
    if args.live_duration and only is None:
        print()
        _live(args.live_duration)
        print()
        _live(0.0, localize=True)
    return 0


def _live(duration: float, localize: bool = False) -> int:
    """The live section (``duration`` [s] of franky-sim), or with ``localize`` the
    live-localize one (its own length: ten pushes)."""
    import importlib.util

    name = "live-localize" if localize else "live"
    if importlib.util.find_spec("franky") is None or importlib.util.find_spec("franky_sim") is None:
        print(f'{name}: skipped, franky-control and franky-sim are not installed (pip install'
              ' "ndo_pin[test]" on Linux x86_64)')  # fmt: skip
        return 0
    if localize:
        from ndo_pin.bench.live_localize import bench_live_localize, format_live_localize

        print(format_live_localize(bench_live_localize()), flush=True)
        return 0
    from ndo_pin.bench.live import bench_live, format_live

    print(format_live(bench_live(duration, bare=min(10.0, duration))), flush=True)
    return 0
