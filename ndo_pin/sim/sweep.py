"""Payload sweep rows: case 2 (friction + payload) at one payload mass, with and without NDO.

Each payload is an independent task (``sweep_row``); ``ndo_pin.study.payload_sweep`` runs
several on any of the study's schedulers (serial, processes, Dask). The runs are
deterministic, so the results equal the serial ones exactly.
"""

from __future__ import annotations

from dataclasses import dataclass

from ndo_pin.checks import finite_number
from ndo_pin.errors import InvalidInputError
from ndo_pin.sim.metrics import RunMetrics, run_metrics
from ndo_pin.sim.scenarios import FRICTION_PAYLOAD, Scenario
from ndo_pin.sim.simulate import ObserverSpec, simulate

__all__ = ["DEFAULT_PAYLOADS", "SweepRow", "sweep_row"]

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


def sweep_row(
    mass: float,
    scenario: Scenario = FRICTION_PAYLOAD,
    observer: ObserverSpec | None = None,
    duration: float | None = None,
) -> SweepRow:
    """Both runs (without, with NDO) of ``scenario`` at payload ``mass`` [kg], ≥ 0.

    Module level, so that process pools and clusters can pickle it; the sweep over several
    masses on any scheduler is ``ndo_pin.study.payload_sweep``.

    Args:
        mass: the payload mass [kg]; the payload's frame and shape are kept.
        scenario: the case to vary (default case 2).
        observer: an observer spec (class or ``factory(model)``); ``None`` for the NDO.
        duration: simulated time per run [s]; ``None`` for the scenario's.
    """
    mass = finite_number("payload mass", mass, "[kg]")
    if mass < 0.0:
        raise InvalidInputError(f"expected a finite payload mass >= 0 [kg], got {mass!r}")
    case = scenario.with_payload_mass(mass)
    metrics = [
        run_metrics(simulate(case, compensate, observer, duration), case.transient)
        for compensate in (False, True)
    ]
    return SweepRow(payload_kg=mass, without=metrics[0], with_ndo=metrics[1])
