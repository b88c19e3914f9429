"""Draw one sample of a study: the true robot and its unknowns, seeded by the sample's index.

Sample i draws from ``numpy.random.default_rng((spec.seed, i))`` in a fixed order, so its
parameters depend only on (spec, i): not on which worker runs it, in which chunk, or in
which order, which is what makes a study's table identical however it is scheduled.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ndo_pin.checks import integer, positive_vector
from ndo_pin.errors import InvalidInputError
from ndo_pin.friction import JointFriction
from ndo_pin.sim.payload import Payload
from ndo_pin.sim.scenarios import Scenario
from ndo_pin.study.spec import Range, StudySpec

__all__ = ["Draw", "draw", "perturbed_model"]


@dataclass(frozen=True)
class Draw:
    """One sample's drawn values.

    Attributes:
        index: the sample's index.
        scenario: the base scenario with the true robot and the drawn unknowns.
        gain_scale: the factor on every observer's gain.
        parameters: name -> value of everything drawn, for the table (per-link and
            per-joint values numbered from 1; ``model_error`` is the largest |u|).
    """

    index: int
    scenario: Scenario
    gain_scale: float
    parameters: dict[str, float]


def perturbed_model(
    nominal: pin.Model, mass: np.ndarray, com: np.ndarray, inertia: np.ndarray
) -> pin.Model:
    """A copy of ``nominal`` whose body i has mass·mass[i], lever·com[i], I_c·inertia[i].

    Args:
        nominal: the model (not modified).
        mass: factors per moving body (njoints − 1,), each > 0 (a scalar applies to
            every body).
        com: as ``mass``, for the lever.
        inertia: as ``mass``, for the rotational inertia about the mass centre.

    Returns:
        The true robot: rotational inertia scaled about the mass centre keeps it positive
        definite and within the triangle inequality.

    Raises:
        InvalidInputError: ``nominal`` not a model, or factors not positive finite numbers
            of that length.
    """
    if not isinstance(nominal, pin.Model):
        raise InvalidInputError(f"expected nominal as a pinocchio.Model, got {nominal!r:.80}")
    bodies = nominal.njoints - 1
    mass, com, inertia = (
        positive_vector(name, value, bodies)
        for name, value in (("mass", mass), ("com", com), ("inertia", inertia))
    )
    actual = pin.Model(nominal)
    for body in range(1, actual.njoints):
        old = actual.inertias[body]
        i = body - 1
        actual.inertias[body] = pin.Inertia(
            old.mass * mass[i], old.lever * com[i], old.inertia * inertia[i]
        )
    return actual


def _uniform(rng: np.random.Generator, r: Range, size: int | None = None):
    return rng.uniform(r.low, r.high, size)


def draw(spec: StudySpec, index: int, nominal: pin.Model) -> Draw:
    """Sample ``index`` of ``spec`` on the nominal model (its true robot and unknowns).

    Raises:
        InvalidInputError: ``spec`` not a StudySpec, ``index`` not an integer >= 0, or
            ``nominal`` not a model.
    """
    if not isinstance(spec, StudySpec):
        raise InvalidInputError(f"expected spec as a StudySpec, got {type(spec).__name__}")
    index = integer("index", index, 0)
    if not isinstance(nominal, pin.Model):
        raise InvalidInputError(f"expected nominal as a pinocchio.Model, got {nominal!r:.80}")
    rng = np.random.default_rng((spec.seed, index))
    bodies, nv = nominal.njoints - 1, nominal.nv
    e = spec.model_error
    mass, com, inertia = (1.0 + rng.uniform(-e, e, bodies) for _ in range(3))
    coulomb, viscous = _uniform(rng, spec.coulomb, nv), _uniform(rng, spec.viscous, nv)
    payload, noise = _uniform(rng, spec.payload), _uniform(rng, spec.velocity_noise)
    ripple, gain = _uniform(rng, spec.ripple_scale), _uniform(rng, spec.gain_scale)
    ripples = tuple(
        dataclasses.replace(r, amplitude=tuple(ripple * a for a in r.amplitude))
        for r in spec.base.ripples
    )
    scenario = dataclasses.replace(
        spec.base,
        name=f"{spec.name}-{index}",
        plant_model=perturbed_model(nominal, mass, com, inertia),
        friction=JointFriction(tuple(coulomb.tolist()), tuple(viscous.tolist())),
        payload=Payload(mass=float(payload), frame=spec.payload_frame),
        ripples=ripples,
        velocity_noise=float(noise),
        seed=index,
    )
    parameters = {
        "model_error": float(np.abs(np.concatenate([mass, com, inertia]) - 1.0).max()),
        "payload_kg": float(payload),
        "velocity_noise": float(noise),
        "ripple_scale": float(ripple),
        "gain_scale": float(gain),
    }
    for name, values in (("mass", mass), ("com", com), ("inertia", inertia)):
        parameters.update({f"{name}_scale_{i + 1}": float(v) for i, v in enumerate(values)})
    for name, values in (("coulomb", coulomb), ("viscous", viscous)):
        parameters.update({f"{name}_{i + 1}": float(v) for i, v in enumerate(values)})
    return Draw(index, scenario, float(gain), parameters)
