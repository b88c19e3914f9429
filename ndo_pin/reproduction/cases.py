"""One paper case run twice (without and with NDO compensation) and its metrics."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from ndo_pin.sim.metrics import RunMetrics, run_metrics
from ndo_pin.sim.results import SimulationResult
from ndo_pin.sim.scenarios import Scenario
from ndo_pin.sim.simulate import ObserverSpec, simulate

__all__ = ["CaseResult", "run_case"]


@dataclass(frozen=True)
class CaseResult:
    """Both runs of one case and their metrics.

    Attributes:
        scenario: the case simulated.
        without: the run without NDO compensation (the observer still ran, unused).
        with_ndo: the run with τ − f̂.
        metrics_without: metrics of ``without`` after ``scenario.transient``.
        metrics_with: metrics of ``with_ndo``.
    """

    scenario: Scenario
    without: SimulationResult
    with_ndo: SimulationResult
    metrics_without: RunMetrics
    metrics_with: RunMetrics

    @property
    def improvement(self) -> tuple[float, ...]:
        """Tracking RMSE without / with NDO, per joint [–]."""
        return tuple(
            a / b
            for a, b in zip(
                self.metrics_without.tracking_rmse_rad,
                self.metrics_with.tracking_rmse_rad,
                strict=True,
            )
        )

    @property
    def duration(self) -> float:
        """Simulated time of the runs [s]."""
        return float(self.with_ndo.time[-1])


def run_case(
    scenario: Scenario,
    duration: float | None = None,
    observers: Mapping[str, ObserverSpec] | None = None,
) -> CaseResult:
    """Simulate ``scenario`` without and with NDO compensation and compute the metrics.

    Args:
        scenario: the case.
        duration: simulated time [s]; ``None`` for the scenario's own.
        observers: label -> observer spec to run, estimation only, in the run without
            compensation (all read its samples; its ``estimates`` keep them), the first
            being the scenario's NDO; ``None`` runs that NDO alone. The control does not
            depend on them, so neither do the metrics.
    """
    without = simulate(scenario, compensate=False, duration=duration, observers=observers)
    with_ndo = simulate(scenario, compensate=True, duration=duration)
    return CaseResult(
        scenario=scenario,
        without=without,
        with_ndo=with_ndo,
        metrics_without=run_metrics(without, scenario.transient),
        metrics_with=run_metrics(with_ndo, scenario.transient),
    )
