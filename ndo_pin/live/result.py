"""What a live run gives (``LiveResult``), and what it needs of a contact detector
(``StreamingDetector``): the types ``ndo_pin.live.estimator.LiveEstimator`` works with."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from ndo_pin.estimation.result import Estimate
from ndo_pin.live.cost import StepTiming
from ndo_pin.live.cycle import skipped_cycles
from ndo_pin.logs.joint_log import JointLog
from ndo_pin.residual.contacts import Contact

__all__ = ["LiveResult", "StreamingDetector"]


@runtime_checkable
class StreamingDetector(Protocol):
    """What the live estimator needs of an online contact detector: the shape of
    ``ndo_pin.residual.detector.ContactDetector``."""

    def update(self, t: float, f_hat: np.ndarray) -> int:
        """Take the estimate at t [s] ((nv,), a view: copy what you keep); return a code,
        nonzero (``STARTED``, ``ENDED``) when an event is confirmed or ends at this sample."""
        ...

    def finish(self, t: float | None = None) -> int:
        """Close an event still open at the last sample t [s]."""
        ...

    @property
    def events(self) -> Sequence[Contact]:
        """The ended events, in time order."""
        ...


@dataclass(frozen=True, eq=False)
class LiveResult:
    """What a live run saw and estimated; arrays are read-only.

    Attributes:
        log: the samples as a ``JointLog`` (N rows, the model's joint names; ``source`` is
            ``"live"``); its ``dq`` is the velocity the observer used (the filtered one when
            a velocity filter ran), so ``ndo_pin.estimate`` on it gives ``estimate``.
        estimate: the live estimate at every row [N·m], (N, nv).
        contacts: the detector's events, in time order (empty without a detector); one
            still open at the last sample ends there.
        timing: the cost of each step, if the estimator was built with ``timed=True``.
        dropped: rows lost because the run outgrew ``capacity`` (the log holds the last
            ``capacity`` rows; offline estimation then starts from zeros at its first row,
            so it agrees with the live estimate only once that transient has died out).
        dq_measured: the measured velocities [rad/s], (N, nv), when a velocity filter ran.
    """

    log: JointLog
    estimate: Estimate
    contacts: tuple[Contact, ...]
    timing: StepTiming | None
    dropped: int
    dq_measured: np.ndarray | None

    def __post_init__(self) -> None:
        if self.dq_measured is not None:
            self.dq_measured.flags.writeable = False

    @property
    def missed(self) -> int:
        """The robot's 1 ms cycles between the log's first and last rows that no row holds:
        callbacks the robot library dropped or never made (a starved Python thread; franky
        drops what it cannot deliver), 0 when every cycle arrived."""
        return skipped_cycles(self.log.t)
