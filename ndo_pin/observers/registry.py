"""The momentum-balance observers by name, with the one gain a command line sets for each.

``python -m ndo_pin estimate --observer``, ``live --observer`` and the studies' observer kinds
name them ``smo`` (``SlidingModeObserver``, its bandwidth ω), ``kalman``
(``KalmanDisturbanceObserver``, its disturbance rate r) and ``fdo``
(``FilteredDynamicsObserver``, its bandwidth ω); every other setting keeps its default.
"""

from __future__ import annotations

import pinocchio as pin

from ndo_pin.friction import FrictionModel
from ndo_pin.observers.filtered import FilteredDynamicsObserver
from ndo_pin.observers.kalman import KalmanDisturbanceObserver
from ndo_pin.observers.sliding_mode import SlidingModeObserver

__all__ = ["FAMILY", "family_observer"]

FAMILY = {
    "smo": (SlidingModeObserver, "bandwidth", 45.0, "ω [rad/s]"),
    "kalman": (KalmanDisturbanceObserver, "rate", 10.0, "r [N·m/s]"),
    "fdo": (FilteredDynamicsObserver, "bandwidth", 45.0, "ω [rad/s]"),
}
"""name -> (class, the keyword the gain sets, its default, its symbol and unit)."""


def family_observer(
    kind: str,
    model: pin.Model,
    gain: float | None = None,
    friction: FrictionModel | None = None,
):
    """The observer ``kind`` (a key of ``FAMILY``) on ``model`` with its gain (the default if
    ``None``) and ``friction``."""
    cls, keyword, default, _ = FAMILY[kind]
    return cls(model, friction=friction, **{keyword: default if gain is None else gain})
