"""``Contact``: one contact event, as the streaming detector and ``detect_contacts`` give it."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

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
        link: where on the arm it was touched (``ndo_pin.contact``, when localized): the URDF
            name of the link; None if not localized or beyond point localization.
        point: the contact point, world frame [m], (3,) (NaN if not localized).
        force: the force there at the residual's peak, world frame [N], (3,) (NaN if not).
        misfit: the weighted misfit of the best candidate (χ, dimensionless; NaN if not).
        spread: the largest distance of the candidates consistent with the noise from
            ``point`` [m] (NaN if not localized).
        localization: the whole ``EventLocalization`` (per sample too), or None.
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
    link: str | None = None
    point: np.ndarray = field(default_factory=lambda: np.full(3, math.nan))
    force: np.ndarray = field(default_factory=lambda: np.full(3, math.nan))
    misfit: float = math.nan
    spread: float = math.nan
    localization: Any = None

    def __post_init__(self) -> None:
        for name in ("point", "force"):  # given as lists by a caller, kept as arrays
            object.__setattr__(self, name, np.array(getattr(self, name), dtype=float))
        for name in ("peak", "tare", "point", "force"):
            getattr(self, name).flags.writeable = False

    @property
    def duration(self) -> float:
        """end − start [s]."""
        return self.end - self.start
