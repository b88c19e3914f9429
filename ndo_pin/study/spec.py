"""A robustness study as data: a base scenario, the observers, and what is drawn per sample.

Every distribution is uniform on a closed ``Range`` (low == high fixes the value). Model
errors are RELATIVE: the true robot's link i has mass m_i (1 + u), mass centre c_i (1 + u)
(component-wise, in the link frame) and rotational inertia about its mass centre I_i (1 + u),
each u drawn in [−error, +error] per link and quantity; the controller and the observers
keep the nominal model. Friction coefficients are drawn per joint in absolute ranges, the
payload mass in kg at ``payload_frame``, the velocity noise σ in rad/s, the ripple
amplitude as a factor on the base scenario's ripples, the observer gains as one factor on
every observer's gain.
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import asdict, dataclass

import pinocchio as pin

from ndo_pin.checks import finite_number, integer
from ndo_pin.errors import InvalidInputError
from ndo_pin.observers.base import DisturbanceObserver
from ndo_pin.observers.linear_dob import LinearDisturbanceObserver
from ndo_pin.observers.momentum import MomentumObserver
from ndo_pin.observers.nonlinear import NonlinearDisturbanceObserver
from ndo_pin.observers.registry import FAMILY, family_observer
from ndo_pin.sim.scenarios import Scenario

__all__ = ["KINDS", "ObserverChoice", "Range", "StudySpec"]

_RANGES = ("coulomb", "viscous", "payload", "velocity_noise", "ripple_scale", "gain_scale")

KINDS = ("ndo", "momentum", "dob1", "dob2", "smo", "kalman", "fdo")
"""Observer kinds: the paper's NDO (gain c of Y = c·X), the momentum observer (K), the
classical DOB with a first- or second-order Q filter (bandwidth ω), and the momentum-balance
family of ``observers.registry``: sliding-mode (ω), Kalman (r [N·m/s]), filtered dynamics (ω)."""


@dataclass(frozen=True)
class Range:
    """A uniform distribution on [low, high] (a fixed value when low == high)."""

    low: float
    high: float

    def __post_init__(self) -> None:
        low, high = (_real(f"the range's {name}", getattr(self, name)) for name in ("low", "high"))
        if not (math.isfinite(low) and math.isfinite(high) and low <= high):
            raise InvalidInputError(
                f"expected a range with finite low <= high, got {self.low!r}, {self.high!r}"
            )


def _real(name: str, value: object) -> float:
    """A real number as a float (NaN and inf kept for the caller's check; no str or bool)."""
    try:
        return finite_number(name, value)
    except InvalidInputError:
        if isinstance(value, float):  # NaN or inf: the caller's message says what it expects
            return value
        raise


@dataclass(frozen=True)
class ObserverChoice:
    """One observer of the study, built on the nominal model of each sample.

    Attributes:
        label: the name in the table (unique within a study).
        kind: one of ``KINDS``.
        gain: c [N·m·s/rad] for ``"ndo"``, K [1/s] for ``"momentum"``, ω [rad/s] for DOBs,
            ``"smo"`` and ``"fdo"``, r [N·m/s] for ``"kalman"``.
    """

    label: str
    kind: str
    gain: float

    def __post_init__(self) -> None:
        if not isinstance(self.label, str) or not self.label:
            raise InvalidInputError(f"expected an observer label as a string, got {self.label!r}")
        if self.kind not in KINDS:
            raise InvalidInputError(f"expected an observer kind in {KINDS}, got {self.kind!r}")
        gain = _real(f"the gain of {self.label!r}", self.gain)
        if not (math.isfinite(gain) and gain > 0.0):
            raise InvalidInputError(f"expected a gain > 0 for {self.label!r}, got {self.gain!r}")

    def build(self, model: pin.Model, scale: float = 1.0) -> DisturbanceObserver:
        """The observer on ``model`` at gain × ``scale``."""
        gain = self.gain * scale
        if self.kind == "ndo":
            return NonlinearDisturbanceObserver(model, gain)
        if self.kind == "momentum":
            return MomentumObserver(model, gain)
        if self.kind in FAMILY:
            return family_observer(self.kind, model, gain)
        return LinearDisturbanceObserver(model, gain, order=1 if self.kind == "dob1" else 2)


@dataclass(frozen=True)
class StudySpec:
    """What a study draws and runs.

    Attributes:
        name: label of the study (file names, figure title).
        base: the scenario every sample starts from (robot, reference, controller, timing,
            ripples to scale); its ``friction``, ``payload`` and ``velocity_noise`` are
            replaced by the drawn ones.
        observers: the observers compared, each run on every sample.
        model_error: ±fraction of the link masses, mass centres and inertias (e.g. 0.2).
        coulomb: Coulomb level per joint [N·m].
        viscous: viscous coefficient per joint [N·m·s/rad].
        payload: payload mass [kg] at ``payload_frame`` (a point mass).
        payload_frame: the frame the payload is held at.
        velocity_noise: σ of the white noise on the measured q̇ [rad/s].
        ripple_scale: factor on the amplitudes of ``base.ripples``.
        gain_scale: factor on every observer's gain.
        improvement_target: the tracking gain (RMSE without / with) a sample must reach to
            count as kept (the paper's arm reaches 13–26×; 5× is the issue's target).
        seed: the study's seed; sample i draws from ``numpy.random.default_rng((seed, i))``.
    """

    name: str
    base: Scenario
    observers: tuple[ObserverChoice, ...]
    model_error: float = 0.2
    coulomb: Range = Range(0.0, 5.0)
    viscous: Range = Range(0.0, 3.0)
    payload: Range = Range(0.0, 3.0)
    payload_frame: str = "tip"
    velocity_noise: Range = Range(0.0, 0.005)
    ripple_scale: Range = Range(0.5, 1.5)
    gain_scale: Range = Range(1.0, 1.0)
    improvement_target: float = 5.0
    seed: int = 0

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise InvalidInputError(f"expected the study's name as a string, got {self.name!r}")
        if not isinstance(self.base, Scenario):
            raise InvalidInputError(f"expected base as a Scenario, got {type(self.base).__name__}")
        if not isinstance(self.payload_frame, str):
            raise InvalidInputError(
                f"expected payload_frame as a frame name, got {self.payload_frame!r}"
            )
        observers = self.observers
        if isinstance(observers, ObserverChoice) or not isinstance(observers, tuple | list):
            raise InvalidInputError(
                f"expected observers as a tuple of ObserverChoice, got {observers!r:.80}"
            )
        for o in observers:
            if not isinstance(o, ObserverChoice):
                raise InvalidInputError(f"expected observers of ObserverChoice, got {o!r:.80}")
        object.__setattr__(self, "observers", tuple(observers))
        for name in _RANGES:
            if not isinstance(getattr(self, name), Range):
                raise InvalidInputError(
                    f"expected {name} as a Range(low, high), got {getattr(self, name)!r:.80}"
                )
        _real("model_error", self.model_error)  # checked, not converted: the fingerprint
        target = _real("improvement_target", self.improvement_target)
        if not (math.isfinite(target) and target > 0.0):
            raise InvalidInputError(
                f"expected improvement_target > 0, got {self.improvement_target!r}"
            )
        integer("seed", self.seed, 0)
        labels = [o.label for o in self.observers]
        if not labels or len(set(labels)) != len(labels):
            raise InvalidInputError(f"expected one or more distinct observer labels, got {labels}")
        if not (0.0 <= self.model_error < 1.0):
            raise InvalidInputError(f"expected 0 <= model_error < 1, got {self.model_error!r}")
        if self.coulomb.low < 0.0 or self.viscous.low < 0.0 or self.payload.low < 0.0:
            raise InvalidInputError("expected friction coefficients and payload masses >= 0")
        if self.velocity_noise.low < 0.0 or self.gain_scale.low <= 0.0:
            raise InvalidInputError("expected velocity_noise >= 0 and gain_scale > 0")

    def fingerprint(self) -> str:
        """A hash of everything that decides the rows: a folder's parts belong to one spec."""
        described = {
            "spec": {k: v for k, v in asdict(self).items() if k != "base"},
            "base": repr(self.base),
        }
        text = json.dumps(described, sort_keys=True, default=repr)
        return hashlib.sha256(text.encode()).hexdigest()[:16]
