"""Joint friction: Coulomb, viscous and a constant offset, one implementation for all.

    τ_f(q̇) = F_c ∘ s(q̇) + F_v ∘ q̇ + τ_0       (per joint; resists motion)

The plant subtracts τ_f from the motor torque (``ndo_pin.sim.Plant``); an observer told the
friction adds it back to its residual, so its estimate holds only what is left. The form of
Chen et al. (2000), the paper's ref. [11], with the offset τ_0 that identified drive models
carry (a torque-sensor or current bias that does not depend on the motion).

The ideal Coulomb term F_c sign(q̇) is discontinuous at q̇ = 0, which makes the ODE ill posed
for a fixed-step integrator (chatter around zero velocity). Two regularisations ``s``:

``"tanh"``  s = tanh(q̇ / v_s): smooth everywhere, the usual choice in simulation.
``"band"``  s = clip(q̇ / v_s, −1, 1): the full Coulomb level outside a stiction band
            |q̇| < v_s, linear (a stiff viscous law that holds the joint nearly still) inside.
            Lipschitz, so still well posed, and closer to the ideal law outside the band.

Any other law is a callable ``dq -> τ_f`` (``FrictionModel``); :func:`friction_torque`
evaluates either kind and checks the result's shape.

Reference: W.-H. Chen, D. J. Ballance, P. J. Gawthrop, J. O'Reilly, "A nonlinear disturbance
observer for robotic manipulators", IEEE Trans. Ind. Electron. 47(4):932–938, 2000.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ndo_pin.errors import InvalidInputError

__all__ = ["FORMS", "FrictionModel", "JointFriction", "friction_function", "friction_torque"]

FORMS = ("tanh", "band")
_KEYS = ("coulomb", "viscous", "offset", "form", "velocity_scale")


def _floats(name: str, value: ArrayLike) -> tuple[float, ...]:
    try:
        array = np.array(value, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise InvalidInputError(f"expected {name} as numbers, got {value!r}") from None
    if not np.all(np.isfinite(array)):
        raise InvalidInputError(f"expected finite {name}, got {array.tolist()}")
    return tuple(float(x) for x in array)


@dataclass(frozen=True)
class JointFriction:
    """Coulomb + viscous friction + a constant offset per joint.

    Args:
        coulomb: Coulomb levels F_c [N·m], (nv,), ≥ 0.
        viscous: viscous coefficients F_v [N·m·s/rad], (nv,), ≥ 0.
        offset: constant torque τ_0 [N·m], (nv,), any sign; zeros if ``None``.
        form: regularisation of sign(q̇): ``"tanh"`` or ``"band"`` (module docstring).
        velocity_scale: v_s, the tanh scale or stiction band half-width [rad/s], > 0.

    Raises:
        InvalidInputError: lengths that differ, negative or non-finite coefficients, an
            unknown form or a velocity scale that is not positive.
    """

    coulomb: tuple[float, ...]
    viscous: tuple[float, ...]
    offset: tuple[float, ...] | None = None
    form: str = "tanh"
    velocity_scale: float = 0.01

    def __post_init__(self) -> None:
        if self.form not in FORMS:
            raise InvalidInputError(f"expected form in {FORMS}, got {self.form!r}")
        coulomb, viscous = _floats("coulomb", self.coulomb), _floats("viscous", self.viscous)
        offset = (0.0,) * len(coulomb) if self.offset is None else _floats("offset", self.offset)
        if not len(coulomb) == len(viscous) == len(offset):
            raise InvalidInputError(
                "expected as many coulomb, viscous and offset values, got"
                f" {len(coulomb)}, {len(viscous)} and {len(offset)}"
            )
        if min(coulomb + viscous, default=0.0) < 0.0:
            raise InvalidInputError(
                f"expected friction coefficients >= 0, got coulomb {coulomb}, viscous {viscous}"
            )
        try:
            scale = float(self.velocity_scale)
        except (TypeError, ValueError):
            scale = math.nan
        if not (math.isfinite(scale) and scale > 0.0):
            raise InvalidInputError(
                f"expected velocity_scale > 0 [rad/s], got {self.velocity_scale!r}"
            )
        # Frozen: normalise the fields once (tuples of floats, hashable and JSON-friendly).
        object.__setattr__(self, "coulomb", coulomb)
        object.__setattr__(self, "viscous", viscous)
        object.__setattr__(self, "offset", offset)
        object.__setattr__(self, "velocity_scale", scale)

    @property
    def nv(self) -> int:
        """Number of joints described."""
        return len(self.coulomb)

    @cached_property
    def _arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
        return (
            np.array(self.coulomb, float),
            np.array(self.viscous, float),
            np.array(self.offset, float),
            1.0 / self.velocity_scale,
        )

    def torque(self, dq: ArrayLike) -> np.ndarray:
        """Friction torque τ_f(q̇) resisting the motion [N·m].

        Args:
            dq: joint velocity [rad/s], (nv,) or a batch (N, nv).

        Returns:
            τ_f with the shape of ``dq``.
        """
        coulomb, viscous, offset, inv_scale = self._arrays
        dq = np.asarray(dq, dtype=float)
        if self.form == "tanh":
            level = np.tanh(dq * inv_scale)
        else:
            level = np.clip(dq * inv_scale, -1.0, 1.0)
        return coulomb * level + viscous * dq + offset

    def to_dict(self) -> dict[str, Any]:
        """The parameters as plain lists, floats and a string (``json.dump`` ready)."""
        return {
            "coulomb": list(self.coulomb),
            "viscous": list(self.viscous),
            "offset": list(self.offset),
            "form": self.form,
            "velocity_scale": self.velocity_scale,
        }

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> JointFriction:
        """The inverse of :meth:`to_dict`; ``offset``, ``form`` and ``velocity_scale`` optional.

        Raises:
            InvalidInputError: not a mapping, a missing ``coulomb``/``viscous`` or an unknown key.
        """
        if not isinstance(data, Mapping):
            raise InvalidInputError(f"expected a friction mapping, got {type(data).__name__}")
        unknown = sorted(set(data) - set(_KEYS))
        missing = [key for key in ("coulomb", "viscous") if key not in data]
        if unknown or missing:
            raise InvalidInputError(
                f"expected friction keys {list(_KEYS)} (coulomb and viscous required), got"
                f" missing {missing} and unknown {unknown}"
            )
        return cls(**dict(data))


FrictionModel = JointFriction | Callable[[np.ndarray], ArrayLike]
"""A friction law: a :class:`JointFriction`, or any callable ``dq (nv,) -> τ_f (nv,)`` [N·m]."""


def friction_torque(friction: FrictionModel | None, dq: ArrayLike) -> np.ndarray:
    """τ_f(q̇) of any friction law, resisting the motion [N·m], shaped like ``dq``.

    Args:
        friction: a :class:`JointFriction`, a callable ``dq -> τ_f``, or ``None`` (zeros).
        dq: joint velocity [rad/s], (nv,) (a callable is called once per sample; a
            :class:`JointFriction` also takes a batch (N, nv)).

    Raises:
        InvalidInputError: a callable that returns another shape or non-finite values.
    """
    dq = np.asarray(dq, dtype=float)
    if friction is None:
        return np.zeros_like(dq)
    if isinstance(friction, JointFriction):
        return friction.torque(dq)
    if dq.ndim == 2:
        return np.array([friction_torque(friction, row) for row in dq]).reshape(dq.shape)
    try:
        torque = np.asarray(friction(dq), dtype=float)
    except (TypeError, ValueError) as error:
        raise InvalidInputError(
            f"the friction callable failed on dq {dq.tolist()}: {error}"
        ) from error
    if torque.shape != dq.shape or not np.all(np.isfinite(torque)):
        raise InvalidInputError(
            f"expected the friction callable to return finite values of shape {dq.shape},"
            f" got {torque.tolist()}"
        )
    return torque


def friction_function(
    friction: FrictionModel | None,
) -> Callable[[np.ndarray], np.ndarray] | None:
    """τ_f as a function of one float velocity array, for loops that call it every sample.

    The same numbers as :func:`friction_torque` bit for bit, without its per-call
    conversion and dispatch: a :class:`JointFriction` becomes one expression over arrays
    formed here once.

    Args:
        friction: a :class:`JointFriction`, a callable ``dq -> τ_f``, or ``None``.

    Returns:
        ``dq (nv,) float array -> τ_f (nv,)`` [N·m], or ``None`` for no friction.
    """
    if friction is None:
        return None
    if not isinstance(friction, JointFriction):
        return lambda dq: friction_torque(friction, dq)
    coulomb, viscous, offset, inv_scale = friction._arrays
    # 1/v_s as an array: the same products as the scalar, without converting it each call.
    inv = np.full(friction.nv, inv_scale)
    if friction.form == "tanh":
        tanh = np.tanh
        return lambda dq: coulomb * tanh(dq * inv) + viscous * dq + offset
    clip = np.clip
    return lambda dq: coulomb * clip(dq * inv, -1.0, 1.0) + viscous * dq + offset
