"""What each live step cost: the durations a run measured, and their percentiles."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["StepTiming"]


@dataclass(frozen=True, eq=False)
class StepTiming:
    """The wall-clock cost of ``LiveEstimator.step`` per sample (``time.perf_counter_ns``
    at its entry and exit: observer, velocity filter, detector, recorder and checks; not
    the caller's own work such as reading the robot's state).

    Attributes:
        durations: cost of each recorded step [s], (N,), in the order of the log's rows.
    """

    durations: np.ndarray

    def __post_init__(self) -> None:
        self.durations.flags.writeable = False

    def percentile(self, p: float) -> float:
        """The p-th percentile of the cost [s] (NaN with no sample)."""
        return float(np.percentile(self.durations, p)) if len(self.durations) else float("nan")

    @property
    def p50(self) -> float:
        """Median cost [s]."""
        return self.percentile(50.0)

    @property
    def p99(self) -> float:
        """99th percentile of the cost [s]."""
        return self.percentile(99.0)

    @property
    def max(self) -> float:
        """Largest cost [s] (NaN with no sample)."""
        return float(self.durations.max()) if len(self.durations) else float("nan")

    def summary(self) -> str:
        """One line: ``p50 … µs, p99 … µs, max … µs over N steps``."""
        return (
            f"p50 {self.p50 * 1e6:.1f} µs, p99 {self.p99 * 1e6:.1f} µs,"
            f" max {self.max * 1e6:.1f} µs over {len(self.durations)} steps"
        )
