"""The result of running an observer over a log, and the observer settings it records."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = ["Estimate", "observer_settings"]


@dataclass(frozen=True, eq=False)
class Estimate:
    """An observer's estimate at every sample of a log; arrays are read-only.

    Attributes:
        t: the log's time stamps [s], (N,).
        f_hat: the estimate of f_dis at t[k], [N·m], (N, nv), from samples ≤ k and the
            torque tau[k−1] held over [t[k−1], t[k]] (``update``'s convention); f_hat[0] is
            the initial estimate (zeros) unless the run continues an earlier chunk.
        joint_names: the nv joint names, in the model's order.
        observer: the observer's class name.
        settings: the observer's settings (gain, method, friction, ...), JSON-friendly.
    """

    t: np.ndarray
    f_hat: np.ndarray
    joint_names: tuple[str, ...]
    observer: str
    settings: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for array in (self.t, self.f_hat):
            array.flags.writeable = False

    def __len__(self) -> int:
        return len(self.t)

    @property
    def lag(self) -> float:
        """f̂'s low-frequency lag behind f_dis [s]: 1/K for a momentum observer (f̂ = K/(s + K)
        f_dis per joint; the mean of 1/K_jj for a diagonal gain of several values), 1/ω for
        the filtered-dynamics and 2/ω for the sliding-mode observer (ω²/(s + ω)², its linear
        part), means over joints; else 0 (not known in closed form, e.g. the Kalman filter's
        depends on M). ``estimate_payload``'s default ``delay``."""
        per_bandwidth = {"FilteredDynamicsObserver": 1.0, "SlidingModeObserver": 2.0}
        if self.observer in per_bandwidth:
            omega = np.asarray(self.settings.get("bandwidth", 0.0), dtype=float)
            if omega.ndim != 1 or not np.all(omega > 0.0):
                return 0.0
            return float(np.mean(per_bandwidth[self.observer] / omega))
        if self.observer != "MomentumObserver":
            return 0.0
        gain = np.asarray(self.settings.get("gain", 0.0), dtype=float)
        if gain.ndim != 2 or gain.shape[0] != gain.shape[1]:
            return 0.0
        diagonal = np.diag(gain)
        if np.any(gain != np.diag(diagonal)) or not np.all(diagonal > 0.0):
            return 0.0
        return float(np.mean(1.0 / diagonal))

    def write_csv(self, path) -> None:
        """Write ``t`` and ``f_hat_<joint>`` columns, the settings in a comment line."""
        from ndo_pin.estimation.output import write_estimate_csv

        write_estimate_csv(self, path)

    def write_parquet(self, path) -> None:
        """Write the same columns as Parquet, the settings in the metadata."""
        from ndo_pin.estimation.output import write_estimate_parquet

        write_estimate_parquet(self, path)


def _friction_setting(friction: Any) -> Any:
    if friction is None:
        return None
    to_dict = getattr(friction, "to_dict", None)
    return to_dict() if callable(to_dict) else f"callable {getattr(friction, '__name__', '?')}"


def observer_settings(observer: Any) -> dict[str, Any]:
    """The public settings of an ndo_pin observer as plain lists, floats and strings."""
    settings: dict[str, Any] = {}
    names = ("method", "gain", "bandwidth", "order", "nominal", "rate", "velocity_noise")
    for name in (*names, "steady", "design_dt"):
        if hasattr(observer, name):
            value = getattr(observer, name)
            settings[name] = value.tolist() if isinstance(value, np.ndarray) else value
    settings["friction"] = _friction_setting(getattr(observer, "friction", None))
    return settings
