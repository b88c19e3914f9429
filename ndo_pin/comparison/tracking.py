"""Closed-loop tracking with each observer compensating: the test of the paper's claim.

The paper's claim against linear DOBs is about control: computed torque on the nominal
model with the estimate subtracted, τ = CTC(q, q̇) − f̂, tracks better with the NDO. The
estimation error does not test that for the decoupled DOB: its output holds gravity,
Coriolis and coupling by construction, so its error against f_dis mostly measures G. Here
every observer of the comparison in turn closes the loop of both paper cases (``sim.simulate``
with that observer compensating, nothing else changed), and the tracking error is compared.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ndo_pin.comparison.study import observers_for
from ndo_pin.errors import InvalidInputError
from ndo_pin.sim.metrics import run_metrics
from ndo_pin.sim.scenarios import SCENARIOS
from ndo_pin.sim.simulate import simulate

__all__ = ["NONE", "TrackingComparison", "closed_loop_tracking"]

NONE = "no compensation"


@dataclass(frozen=True)
class TrackingComparison:
    """Tracking of the paper's cases with each observer compensating.

    Attributes:
        rmse: case -> label -> tracking RMSE per joint after the case's transient [rad],
            (3,); label ``NONE`` for the loop without compensation.
        duration: simulated time of each run [s].
    """

    rmse: Mapping[str, Mapping[str, np.ndarray]]
    duration: float

    def norm(self, case: str, label: str) -> float:
        """‖tracking RMSE‖ over the joints [rad]."""
        return float(np.linalg.norm(self.rmse[case][label]))

    def ratio(self, numerator: str, denominator: str) -> dict[str, float]:
        """case -> ‖RMSE‖ with ``numerator`` compensating / with ``denominator`` [–]."""
        return {c: self.norm(c, numerator) / self.norm(c, denominator) for c in self.rmse}

    def table(self) -> str:
        """Plain text: one row per observer, ‖RMSE‖ [rad] per case."""
        cases = list(self.rmse)
        lines = [f"{'compensating with':18}" + "".join(f"{c:>18}" for c in cases)]
        for label in self.rmse[cases[0]]:
            lines.append(f"{label:18}" + "".join(f"{self.norm(c, label):18.2e}" for c in cases))
        return "\n".join(lines)


def closed_loop_tracking(
    duration: float = 10.0, cases: Sequence[str] = tuple(SCENARIOS)
) -> TrackingComparison:
    """Run each paper case once per observer of the comparison, that observer compensating.

    The observers are those of the paper-case comparison (``observers_for("arm3r",
    decoupled=True, matched=True)``), plus the loop without compensation. About 13 s of
    computing for 10 s runs.

    Args:
        duration: simulated time per run [s], longer than the cases' 1 s transient.
        cases: names in ``ndo_pin.sim.scenarios.SCENARIOS``.

    Raises:
        InvalidInputError: an unknown case or a duration that leaves no metrics window.
    """
    unknown = [c for c in cases if c not in SCENARIOS]
    if unknown or not cases:
        raise InvalidInputError(f"expected cases among {list(SCENARIOS)}, got {list(cases)}")
    if not (np.isfinite(duration) and duration > max(SCENARIOS[c].transient for c in cases)):
        raise InvalidInputError(f"expected a duration beyond the 1 s transient, got {duration!r}")
    rmse: dict[str, dict[str, np.ndarray]] = {}
    for case in cases:
        scenario = SCENARIOS[case]
        runs = {NONE: simulate(scenario, compensate=False, duration=duration)}
        for label, make in observers_for("arm3r", decoupled=True, matched=True).items():
            runs[label] = simulate(scenario, compensate=True, observer=make, duration=duration)
        rmse[case] = {
            label: np.array(run_metrics(run, scenario.transient).tracking_rmse_rad)
            for label, run in runs.items()
        }
    return TrackingComparison(rmse, float(duration))
