"""The payload sweep of ``reproduce`` on the study's schedulers: one task per payload mass."""

from __future__ import annotations

import math
from collections.abc import Iterable
from concurrent.futures import Executor

from tqdm import tqdm

from ndo_pin.checks import finite_number
from ndo_pin.errors import InvalidInputError
from ndo_pin.sim.scenarios import FRICTION_PAYLOAD, Scenario
from ndo_pin.sim.simulate import ObserverSpec
from ndo_pin.sim.sweep import DEFAULT_PAYLOADS, SweepRow, sweep_row
from ndo_pin.study.execution import run_tasks

__all__ = ["check_payloads", "payload_sweep"]


def check_payloads(payloads: Iterable[float]) -> list[float]:
    """The payload masses as floats [kg], one or more, each finite and ≥ 0.

    Raises:
        InvalidInputError: not numbers, none, or one negative or non-finite.
    """
    try:
        masses = [float(m) for m in payloads]
    except (TypeError, ValueError):
        raise InvalidInputError(f"expected payload masses in kg, got {payloads!r}") from None
    if not masses or not all(math.isfinite(m) and m >= 0.0 for m in masses):
        raise InvalidInputError(f"expected one or more finite payload masses >= 0, got {masses}")
    return masses


def payload_sweep(
    payloads: Iterable[float] = DEFAULT_PAYLOADS,
    scenario: Scenario = FRICTION_PAYLOAD,
    scheduler: str | Executor | None = "serial",
    observer: ObserverSpec | None = None,
    duration: float | None = None,
    progress: bool = False,
    workers: int = 2,
) -> list[SweepRow]:
    """Run ``scenario`` at each payload mass, with and without NDO (``sim.sweep.sweep_row``).

    Args:
        payloads: payload masses [kg], each ≥ 0.
        scenario: the case to vary (default case 2); its payload's frame and shape are kept.
        scheduler: any scheduler of ``ndo_pin.study.execution`` (an Executor too); ``None``
            for ``"serial"``.
        observer: a picklable observer spec; ``None`` for the paper's NDO.
        duration: simulated time per run [s]; ``None`` for the scenario's.
        progress: a tqdm bar on the terminal.
        workers: processes of ``"processes"`` and ``"local"``.

    Returns:
        One ``SweepRow`` per payload, in the given order, whatever ran them.

    Raises:
        InvalidInputError: bad payload masses (``check_payloads``), a duration that is not
            a positive number of seconds, or a scenario that is not one, before anything runs.
    """
    masses = check_payloads(payloads)
    if not isinstance(scenario, Scenario):
        raise InvalidInputError(f"expected scenario as a Scenario, got {type(scenario).__name__}")
    if duration is not None and not finite_number("duration", duration, "[s]") > 0.0:
        raise InvalidInputError(f"expected duration [s] > 0 or None, got {duration!r}")
    tasks = [(mass, scenario, observer, duration) for mass in masses]
    rows: list[SweepRow | None] = [None] * len(masses)
    done = run_tasks(sweep_row, tasks, scheduler or "serial", workers)
    for index, row in tqdm(done, total=len(masses), desc="payload sweep", unit="payload",
                           disable=not progress):  # fmt: skip
        rows[index] = row
    return rows
