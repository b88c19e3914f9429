"""Payload sweep: case 2 (friction + payload) at several payload masses, with and without NDO.

Each payload is an independent task, so the sweep maps over any
``concurrent.futures.Executor`` (a ``ProcessPoolExecutor`` here, a Dask or Ray executor on a
cluster); the runs are deterministic, so the results equal the serial ones exactly.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass
from functools import partial

import numpy as np

from ndo_pin.errors import InvalidInputError
from ndo_pin.sim.metrics import RunMetrics, run_metrics
from ndo_pin.sim.scenarios import FRICTION_PAYLOAD, Scenario
from ndo_pin.sim.simulate import ObserverSpec, simulate

__all__ = ["DEFAULT_PAYLOADS", "SweepRow", "payload_sweep"]

DEFAULT_PAYLOADS = (0.0, 1.0, 2.0, 3.0, 4.0, 5.0)
"""Payload masses of the default sweep [kg]: 0 to 2.5 times one link's mass."""


@dataclass(frozen=True)
class SweepRow:
    """One payload of the sweep.

    Attributes:
        payload_kg: the payload mass [kg].
        without: metrics of the run without NDO compensation.
        with_ndo: metrics of the run with it.
    """

    payload_kg: float
    without: RunMetrics
    with_ndo: RunMetrics

    @property
    def rmse_without_rad(self) -> float:
        """Norm over joints of the tracking RMSE without NDO [rad]."""
        return self.without.tracking_rmse_norm

    @property
    def rmse_with_rad(self) -> float:
        """Norm over joints of the tracking RMSE with NDO [rad]."""
        return self.with_ndo.tracking_rmse_norm

    @property
    def improvement(self) -> float:
        """rmse_without_rad / rmse_with_rad."""
        return self.rmse_without_rad / self.rmse_with_rad

    def to_dict(self) -> dict:
        """The metrics.json row (norms, plus per-joint detail)."""
        return {
            "payload_kg": self.payload_kg,
            "rmse_without_rad": self.rmse_without_rad,
            "rmse_with_rad": self.rmse_with_rad,
            "improvement": self.improvement,
            "tracking_rmse_without_rad": list(self.without.tracking_rmse_rad),
            "tracking_rmse_with_rad": list(self.with_ndo.tracking_rmse_rad),
        }


def _sweep_task(
    mass: float,
    scenario: Scenario,
    observer: ObserverSpec | None,
    duration: float | None,
) -> SweepRow:
    """Both runs for one payload (module level so that process pools can pickle it)."""
    case = scenario.with_payload_mass(mass)
    metrics = [
        run_metrics(simulate(case, compensate, observer, duration), case.transient)
        for compensate in (False, True)
    ]
    return SweepRow(payload_kg=float(mass), without=metrics[0], with_ndo=metrics[1])


def payload_sweep(
    payloads: Iterable[float] = DEFAULT_PAYLOADS,
    scenario: Scenario = FRICTION_PAYLOAD,
    executor: Executor | None = None,
    observer: ObserverSpec | None = None,
    duration: float | None = None,
    progress: bool = False,
) -> list[SweepRow]:
    """Run ``scenario`` at each payload mass, with and without NDO.

    Args:
        payloads: payload masses [kg], each ≥ 0.
        scenario: the case to vary (default case 2); its payload's frame and shape are kept.
        executor: any ``concurrent.futures.Executor``; ``None`` runs serially in-process.
        observer: a picklable observer spec (class or ``factory(model)``); ``None``
            for the paper's NDO.
        duration: simulated time per run [s]; ``None`` for the scenario's.
        progress: show a tqdm bar on the terminal.

    Returns:
        One ``SweepRow`` per payload, in the given order.
    """
    masses: Sequence[float] = [float(m) for m in payloads]
    if not masses or min(masses) < 0.0 or not np.all(np.isfinite(masses)):
        raise InvalidInputError(f"expected one or more finite payload masses >= 0, got {masses}")
    task = partial(_sweep_task, scenario=scenario, observer=observer, duration=duration)
    rows = map(task, masses) if executor is None else executor.map(task, masses)
    if progress:
        from tqdm import tqdm

        rows = tqdm(rows, total=len(masses), desc="payload sweep", unit="payload")
    return list(rows)
