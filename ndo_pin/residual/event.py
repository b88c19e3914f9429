"""``Contact``: one contact event, as the streaming detector and ``detect_contacts`` give it."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ndo_pin.wrench import WrenchEstimate

__all__ = ["Contact"]


@dataclass(frozen=True, eq=False)
class Contact:
    """One contact event.

    f̂ below is the residual as the detector sees it: through its ``smooth`` filter (one
    sample by default, ``ndo_pin.residual.detector``).

    Attributes:
        start: first sample above a threshold [s] (the detection time).
        end: last sample above the hysteresis level, or where the residual settled on a new
            level (``retared``) [s].
        peak_time: the sample where max_j |f̂_j − μ_j|/T_j peaks [s].
        peak: per joint, f̂_j − μ_j where |f̂_j − μ_j| is largest within the event (μ the
            tare at the start) [N·m], (nv,).
        significant: per joint, whether its peak exceeds its threshold, (nv,).
        joint: index (velocity order) of the most distal significant joint.
        joint_name: its name: the contact is on the link it moves, or beyond.
        wrench: the wrench at the chosen frame at the peak, or None if not asked.
        onset: the last sample before ``start`` where every |f̂_j − μ_j| was below its
            hysteresis level [s]: the contact began after it (NaN if none was seen).
        tare: μ at the start [N·m], (nv,) (empty if not recorded).
        retared: whether the event ended by settling on a new level (the tare moved there).
    """

    start: float
    end: float
    peak_time: float
    peak: np.ndarray
    significant: tuple[bool, ...]
    joint: int
    joint_name: str
    wrench: WrenchEstimate | None = None
    onset: float = math.nan
    tare: np.ndarray = field(default_factory=lambda: np.zeros(0))
    retared: bool = False

    def __post_init__(self) -> None:
        self.peak.flags.writeable = False
        self.tare.flags.writeable = False

    @property
    def duration(self) -> float:
        """end − start [s]."""
        return self.end - self.start
