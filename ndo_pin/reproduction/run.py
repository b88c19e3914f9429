"""``reproduce``: the paper's Section 4 on the bundled arm, its metrics and its figures.

Runs both cases (``ndo_pin.sim.scenarios.RIPPLE``, ``FRICTION_PAYLOAD``) without and with the
NDO, then the payload sweep of case 2, and writes into a folder:

* ``metrics.json`` (schema: ``ndo_pin.reproduction.report.metrics_document``);
* ``<case>_{disturbance,joint_angles,control_input,tip_trajectory,tracking_error}.<fmt>``
  (the paper's Figs. 2–8 for each case) and ``payload_sweep.<fmt>``, drawn from the runs
  just made;
* whatever the ``extras`` writers add (the command line adds the observer comparison and
  one meshcat page per case: ``writers.standard_writers``).

Every argument is checked before the first run.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Iterable, Mapping, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass
from pathlib import Path

from tqdm import tqdm

from ndo_pin.errors import InvalidInputError
from ndo_pin.folders import output_folder
from ndo_pin.reproduction.cases import CaseResult, run_case
from ndo_pin.reproduction.report import metrics_document
from ndo_pin.reproduction.writers import PNG, FigureFormat, OutputWriter, write_paper_figures
from ndo_pin.sim.scenarios import SCENARIOS
from ndo_pin.sim.simulate import ObserverSpec
from ndo_pin.sim.sweep import DEFAULT_PAYLOADS, SweepRow
from ndo_pin.study.sweep import check_payloads, payload_sweep

__all__ = ["MIN_WINDOW", "ReproductionResult", "check_duration", "reproduce"]

MIN_WINDOW = 0.5  # [s]: shortest time after the transient the metrics are computed over


@dataclass(frozen=True)
class ReproductionResult:
    """Everything ``reproduce`` computed and wrote.

    Attributes:
        cases: case name → ``CaseResult`` (``"ripple"``, ``"friction_payload"``).
        sweep: the payload sweep rows, in payload order.
        out_dir: where the files went (``None`` if nothing was written).
        files: the files written.
        elapsed_s: wall-clock time of the runs and the writing [s].
    """

    cases: dict[str, CaseResult]
    sweep: list[SweepRow]
    out_dir: Path | None
    files: tuple[Path, ...]
    elapsed_s: float


def check_duration(duration: float | None) -> float | None:
    """``duration`` if the metrics of every case can be computed from runs that long.

    Args:
        duration: simulated time per run [s], or ``None`` for the scenarios' own.

    Raises:
        InvalidInputError: not a finite number, or not at least ``MIN_WINDOW`` longer than
            the cases' transient (metrics over a handful of samples are no metrics).
    """
    if duration is None:
        return None
    if isinstance(duration, bool) or not isinstance(duration, (int, float)):
        raise InvalidInputError(f"expected a duration in seconds, got {duration!r}")
    shortest = max(s.transient for s in SCENARIOS.values()) + MIN_WINDOW
    if not (math.isfinite(duration) and duration >= shortest):
        raise InvalidInputError(
            f"expected a duration of at least {shortest:g} s (the metrics skip the first"
            f" {shortest - MIN_WINDOW:g} s and need {MIN_WINDOW:g} s after it), got {duration!r}"
        )
    return float(duration)


def reproduce(
    out_dir: str | Path | None = "ndo-out",
    duration: float | None = None,
    payloads: Iterable[float] = DEFAULT_PAYLOADS,
    executor: Executor | None = None,
    figures: bool = True,
    progress: bool = True,
    extras: Sequence[OutputWriter] = (),
    style: FigureFormat = PNG,
    observers: Mapping[str, ObserverSpec] | None = None,
) -> ReproductionResult:
    """Run both cases and the payload sweep; write metrics.json and the figures.

    Args:
        out_dir: output folder (created); ``None`` writes nothing.
        duration: simulated time per run [s]; ``None`` for the scenarios' 10 s. At least
            ``MIN_WINDOW`` beyond the 1 s transient.
        payloads: sweep payload masses [kg].
        executor: runs the sweep's payloads (e.g. a ``ProcessPoolExecutor``); ``None`` serial.
        figures: write the paper's figures.
        progress: tqdm bars on the terminal.
        extras: further writers called as ``writer(cases, sweep, out_dir)`` after the
            figures (skipped when ``out_dir`` is ``None``).
        style: figure format and dpi.
        observers: label -> observer spec run, estimation only, in each case's run without
            NDO (``run_case``); ``writers.compared_observers()`` lets the comparison figure
            reuse those runs.

    Returns:
        The runs, the sweep and the list of files.

    Raises:
        InvalidInputError: a bad argument or an unusable folder, before anything runs.
    """
    start = time.perf_counter()
    duration = check_duration(duration)
    masses = check_payloads(payloads)
    style = FigureFormat(*style).checked()
    out = None if out_dir is None else output_folder(out_dir)
    cases = {}
    for scenario in tqdm(list(SCENARIOS.values()), desc="cases", unit="case", disable=not progress):
        cases[scenario.name] = run_case(scenario, duration, observers)
    sweep = payload_sweep(masses, scheduler=executor, duration=duration, progress=progress)
    files: list[Path] = []
    if out is not None:
        metrics_path = out / "metrics.json"
        metrics_path.write_text(json.dumps(metrics_document(cases, sweep), indent=2) + "\n")
        files.append(metrics_path)
        if figures:
            files += write_paper_figures(cases, sweep, out, style)
        for writer in tqdm(extras, desc="extra outputs", unit="writer", disable=not progress):
            files += [Path(path) for path in writer(cases, sweep, out)]
    return ReproductionResult(
        cases=cases,
        sweep=sweep,
        out_dir=out,
        files=tuple(files),
        elapsed_s=time.perf_counter() - start,
    )
