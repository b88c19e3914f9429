"""What a localization returns: one sample (``Localization``), one event
(``EventLocalization`` with its ``SampleTrack``), and the defaults they share."""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

__all__ = [
    "CONSISTENT",
    "DEFAULT_SIGMA",
    "MIN_RANK",
    "SIGMA_FLOOR",
    "EventLocalization",
    "Localization",
    "SampleTrack",
    "residual_sigma",
]

DEFAULT_SIGMA = 0.05  # [N·m] residual noise per joint when none is given
SIGMA_FLOOR = 0.01  # [N·m] the least σ per joint ``residual_sigma`` gives
CONSISTENT = 6.0  # Δχ² about the best score that a consistent candidate stays within
MIN_RANK = 3  # joints that must see a link (rank of its Jacobian) to localize a push on it


def residual_sigma(f_hat: np.ndarray, floor: float = SIGMA_FLOOR) -> np.ndarray:
    """σ per joint [N·m], (nv,): the standard deviation of a contact-free window of the
    residual f_hat (n, nv) [N·m], at least ``floor``.

    The floor stands for what the window cannot show: the model's error while a push moves
    the arm, a sensor's resolution. On the five real Panda touch trials a floor of 0.005 N·m
    on the wrist joints (their quiet σ) let the touches on link 6 be blamed on link 5 in 7 of
    15 touches, 0.01 N·m in 2 (tests/test_contact_touches.py).
    """
    f_hat = np.asarray(f_hat, dtype=float)
    return np.maximum(f_hat.std(axis=0), floor)


def _frozen(*arrays: np.ndarray) -> None:
    for array in arrays:
        array.flags.writeable = False


@dataclass(frozen=True, eq=False)
class Localization:
    """Where one sample's residual says the arm was pushed, and how hard.

    Attributes:
        link: URDF name of the best candidate's link; None when that link is not
            observable (then ``consistent_links[0]`` names it, with no point).
        point: (3,) [m] the contact point in the world frame (NaN when ``link`` is None).
        point_local: (3,) [m] the point in the link's frame (NaN when ``link`` is None).
        force: (3,) [N] the force on the arm in the world frame, inside the friction cone
            about the inward normal (NaN when ``link`` is None).
        misfit: χ = ‖(J_pᵀF − r)/σ‖ of the best candidate (dimensionless; about √nv for a
            right candidate and the right σ).
        spread: [m] the largest distance from ``point`` of a consistent candidate on the
            same link (NaN when ``link`` is None).
        consistent: (n, 3) [m] world points of the candidates whose score is within
            ``CONSISTENT`` of the best (every link).
        consistent_links: the links those lie on, best first.
        observable: False when the joints that move the best link see a push there in
            fewer than ``MIN_RANK`` directions: a point and a force cannot be told.
    """

    link: str | None
    point: np.ndarray
    point_local: np.ndarray
    force: np.ndarray
    misfit: float
    spread: float
    consistent: np.ndarray
    consistent_links: tuple[str, ...]
    observable: bool

    def __post_init__(self) -> None:
        _frozen(self.point, self.point_local, self.force, self.consistent)


class SampleTrack(NamedTuple):
    """Per-sample estimates over an event, N samples.

    Attributes:
        t: (N,) [s] (the sample indices when no times were given).
        point: (N, 3) [m] the contact point in the world frame.
        force: (N, 3) [N] the force in the world frame.
        misfit: (N,) χ per sample.
    """

    t: np.ndarray
    point: np.ndarray
    force: np.ndarray
    misfit: np.ndarray


@dataclass(frozen=True, eq=False)
class EventLocalization:
    """Where an event's residual says the arm was pushed, over the whole event.

    Attributes:
        link, point, point_local, consistent, consistent_links, observable:
            as ``Localization``, for the event (one fixed point on the link).
        force: (3,) [N] world, the force at the residual's peak.
        misfit: χ over the event's samples used (root mean square of the per-sample χ).
        spread: [m] as ``Localization``.
        peak_force: [N] the magnitude of ``force``.
        peak_index: the sample of the residual's peak (largest ‖r/σ‖).
        samples: the per-sample estimates at that point (``SampleTrack``).
    """

    link: str | None
    point: np.ndarray
    point_local: np.ndarray
    force: np.ndarray
    misfit: float
    spread: float
    consistent: np.ndarray
    consistent_links: tuple[str, ...]
    observable: bool
    peak_force: float
    peak_index: int
    samples: SampleTrack

    def __post_init__(self) -> None:
        _frozen(self.point, self.point_local, self.force, self.consistent, *self.samples)
