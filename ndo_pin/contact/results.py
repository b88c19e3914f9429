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
    "RELATIVE_FLOOR",
    "SIGMA_FLOOR",
    "EventLocalization",
    "Localization",
    "SampleTrack",
    "residual_sigma",
]

DEFAULT_SIGMA = 0.05  # [N·m] residual noise per joint when none is given
SIGMA_FLOOR = 0.005  # [N·m] the least σ per joint ``residual_sigma`` gives (a noise-free window)
RELATIVE_FLOOR = 0.2  # the least σ per joint ``residual_sigma`` gives, of the largest joint's
CONSISTENT = 6.0  # Δχ² about the best score that a consistent candidate stays within
MIN_RANK = 3  # joints that must see a link (rank of its Jacobian) to localize a push on it


def residual_sigma(
    f_hat: np.ndarray, floor: float = SIGMA_FLOOR, relative: float = RELATIVE_FLOOR
) -> np.ndarray:
    """σ per joint [N·m], (nv,): the standard deviation of a contact-free window of the
    residual f_hat (n, nv) [N·m], at least ``relative`` times the largest joint's and at
    least ``floor``.

    The floor stands for what the window cannot show: the model's error while a push moves
    the arm, which the light wrist joints' small quiet σ understates. Relative to the largest
    joint's σ, it keeps the joints' weights whatever the observer's gain (the quiet σ of
    every joint grows with it): on the five real Panda touch trials, an absolute floor of
    0.01 N·m put the touched link on top in 58 of 61 touches on links 4–7 at K = 45 but 55 at
    K = 20 (the wrist at the floor, joints 1–4 at half their σ), a fifth of the largest σ in
    60 at both (0.005 N·m absolute at K = 45: link 6 blamed on link 5 in 7 of 15). The
    absolute ``floor`` is for a window with no noise at all (a simulator's): at 0.001 N·m a
    franky-sim push of 19 N on link 4 came out at 586 N (the force's prior,
    ``fit.FORCE_SCALE``, a hundred times weaker against the data). On the MuJoCo truth the
    relative floor moved no link's count by more than one push (tests/test_contact_touches.py,
    docs/contact.md).
    """
    f_hat = np.asarray(f_hat, dtype=float)
    std = f_hat.std(axis=0)
    return np.maximum(std, max(floor, relative * float(std.max(initial=0.0))))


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
