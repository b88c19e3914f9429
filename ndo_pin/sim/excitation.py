"""Reference trajectories built from a model's joint limits, for any robot.

``sinusoids_within_limits``  one slow sinusoid per joint about the middle of its range: the
                             default reference of a ``Scenario`` whose robot has no other.
``multisine_within_limits``  m sinusoids per joint at distinct frequencies with seeded phases:
                             rich free-motion excitation for identification.

Both stay inside the position limits by construction (Σ|a| ≤ fraction × half range) and keep
the peak speed Σ a·2πf under half the velocity limit. Unbounded joints (limits beyond
±1e10, e.g. continuous joints) get a range of ±π about the neutral configuration.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ndo_pin.errors import InvalidInputError
from ndo_pin.sim.reference import MultiSineReference, SinusoidalReference

__all__ = ["joint_ranges", "multisine_within_limits", "sinusoids_within_limits"]


def joint_ranges(model: pin.Model) -> tuple[np.ndarray, np.ndarray]:
    """Middle and half width of each joint's position range [rad], each (nv,).

    Raises:
        InvalidInputError: nq != nv (the references are in joint coordinates).
    """
    if model.nq != model.nv:
        raise InvalidInputError(
            f"expected a model with nq == nv for a joint-space reference, got nq = {model.nq},"
            f" nv = {model.nv}"
        )
    lower = np.array(model.lowerPositionLimit, float)
    upper = np.array(model.upperPositionLimit, float)
    bounded = (np.abs(lower) < 1e10) & (np.abs(upper) < 1e10) & (upper > lower)
    neutral = pin.neutral(model)
    middle = np.where(bounded, 0.5 * (lower + upper), neutral)
    half = np.where(bounded, 0.5 * (upper - lower), np.pi)
    return middle, half


def _speed_scale(model: pin.Model, peak_speed: np.ndarray) -> np.ndarray:
    limit = np.array(model.velocityLimit, float)
    limit = np.where((limit > 0.0) & (limit < 1e10), limit, np.inf)
    return np.minimum(1.0, 0.5 * limit / np.maximum(peak_speed, 1e-300))


def sinusoids_within_limits(
    model: pin.Model,
    fraction: float = 0.3,
    max_amplitude: float = 0.5,
    frequency: float = 0.1,
) -> SinusoidalReference:
    """q_d,i = middle_i + a_i sin(2π f_i t + φ_i) inside the joint limits.

    Args:
        model: the robot (nq == nv).
        fraction: amplitude as a fraction of each joint's half range, in (0, 1].
        max_amplitude: cap on every amplitude [rad].
        frequency: f of joint 1 [Hz]; joint i runs at f·(1, 2, 1.5, 2.5, ...)[i mod 4], with
            phases i·π/3, so the joints do not move in lock step.
    """
    if not (0.0 < fraction <= 1.0 and max_amplitude > 0.0 and frequency > 0.0):
        raise InvalidInputError(
            f"expected 0 < fraction <= 1, max_amplitude > 0, frequency > 0, got {fraction!r},"
            f" {max_amplitude!r}, {frequency!r}"
        )
    middle, half = joint_ranges(model)
    index = np.arange(model.nv)
    freq = frequency * np.array([1.0, 2.0, 1.5, 2.5])[index % 4]
    amplitude = np.minimum(fraction * half, max_amplitude)
    amplitude = amplitude * _speed_scale(model, amplitude * 2.0 * np.pi * freq)
    return SinusoidalReference(
        offset=tuple(middle.tolist()),
        amplitude=tuple(amplitude.tolist()),
        frequency=tuple(freq.tolist()),
        phase=tuple((index * np.pi / 3.0).tolist()),
    )


def multisine_within_limits(
    model: pin.Model,
    harmonics: int = 5,
    base_frequency: float = 0.1,
    fraction: float = 0.5,
    seed: int = 0,
) -> MultiSineReference:
    """A sum of ``harmonics`` sinusoids per joint, all at distinct frequencies.

    Joint i, term j runs at base_frequency·(1 + i + j·nv) [Hz] (no two terms share a
    frequency), with amplitude fraction·half_range_i / (harmonics·(1 + j)) scaled down to
    the speed limit, and a phase drawn uniformly from [0, 2π) with ``seed``.

    Args:
        model: the robot (nq == nv).
        harmonics: sinusoids per joint, ≥ 1.
        base_frequency: lowest frequency [Hz], > 0.
        fraction: Σ_j |a_ij| as a fraction of the half range, in (0, 1].
        seed: seed of the phases.
    """
    if not (isinstance(harmonics, int) and harmonics >= 1):
        raise InvalidInputError(f"expected harmonics as an integer >= 1, got {harmonics!r}")
    if not (0.0 < fraction <= 1.0 and base_frequency > 0.0):
        raise InvalidInputError(
            f"expected 0 < fraction <= 1 and base_frequency > 0, got {fraction!r},"
            f" {base_frequency!r}"
        )
    middle, half = joint_ranges(model)
    nv = model.nv
    terms = np.arange(harmonics)
    freq = base_frequency * (1.0 + np.arange(nv)[:, None] + terms[None, :] * nv)
    weights = 1.0 / (1.0 + terms)
    amplitude = fraction * half[:, None] * weights / weights.sum()
    peak = (amplitude * 2.0 * np.pi * freq).sum(axis=1)
    amplitude = amplitude * _speed_scale(model, peak)[:, None]
    phase = np.random.default_rng(seed).uniform(0.0, 2.0 * np.pi, (nv, harmonics))

    def rows(x: np.ndarray) -> tuple[tuple[float, ...], ...]:
        return tuple(tuple(row) for row in x.tolist())

    return MultiSineReference(tuple(middle.tolist()), rows(amplitude), rows(freq), rows(phase))
