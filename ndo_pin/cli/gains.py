"""The observers of ``estimate`` and ``live`` and their default gains.

One table for both commands: ``--observer`` chooses among ``OBSERVERS``, and ``--gain``
overrides the default. Localizing a touch asks for a quieter residual than detecting one: with
``--localize`` and no ``--gain``, the momentum observer runs at ``LOCALIZING`` (docs/contact.md
measured its table at K = 20; at the detector's K = 45 links 3 and 4 are named 72 and 86 %
of the time, against 81 and 93 %).
"""

from __future__ import annotations

__all__ = ["LOCALIZING", "OBSERVERS", "default_gain"]

OBSERVERS = {"momentum": 45.0, "ndo": 50.0}  # observer -> default gain (K [1/s], c)
OBSERVERS |= {"smo": 45.0, "kalman": 10.0, "fdo": 45.0}  # ω [rad/s], r [N·m/s], ω (registry)
LOCALIZING = 20.0  # [1/s]: the momentum observer's K when it localizes


def default_gain(observer: str, gain: float | None, localize: bool) -> float:
    """The gain to run ``observer`` at: ``gain`` if given, else its default (``LOCALIZING``
    for the momentum observer with ``localize``)."""
    if gain is not None:
        return gain
    if localize and observer == "momentum":
        return LOCALIZING
    return OBSERVERS[observer]
