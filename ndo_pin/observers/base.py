"""The interface every observer shares, and a base class that does the sampling bookkeeping.

Call convention (all observers): ``update(q, dq, tau, dt)`` receives the NEW sample (q, q̇)
at t_k+1 and the torque τ_k that was applied (zero-order hold) over the interval
[t_k, t_k+1] of length dt that just ended; it returns the estimate of f_dis at t_k+1, so a
compensating controller can read it before it chooses the next torque. Sign convention of
eq. (3): M q̈ + C q̇ + G = τ + f_dis.

What the model already knows is not estimated: Pinocchio's CRBA, RNEA and ABA include
``model.armature`` (rotor inertia, added to M's diagonal), so every observer's M already
holds it; and a known joint friction τ_f(q̇) (``friction=``, ``ndo_pin.friction``) is taken
off the held torque, τ_k − τ_f(q̇_k) at the interval's first sample, so f̂ estimates
f_dis + τ_f: the disturbance the model with its friction does not explain.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Protocol, runtime_checkable

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from ndo_pin.checks import finite_number, real_array
from ndo_pin.errors import InvalidInputError
from ndo_pin.friction import FrictionModel, JointFriction, friction_function
from ndo_pin.models.source import as_model

__all__ = ["DisturbanceObserver", "ObserverFactory", "SampledObserver"]


@runtime_checkable
class DisturbanceObserver(Protocol):
    """What the simulation harness, plots and benchmarks need of an observer."""

    @property
    def model(self) -> pin.Model:
        """The nominal model the observer inverts."""
        ...

    @property
    def estimate(self) -> np.ndarray:
        """A copy of the current estimate of f_dis [N·m], (nv,)."""
        ...

    def update(self, q: ArrayLike, dq: ArrayLike, tau: ArrayLike, dt: float) -> np.ndarray:
        """Take the new sample and the torque of the last interval; return the estimate."""
        ...

    def reset(self, q: ArrayLike | None = None, dq: ArrayLike | None = None, estimate=None) -> None:
        """Forget the past: optionally start from a sample and an initial estimate."""
        ...


ObserverFactory = Callable[[pin.Model], DisturbanceObserver]
"""Builds an observer on the nominal model it is given (module level, to be picklable for
process pools and clusters): ``factory(model) -> observer``."""


_FLOAT64 = np.dtype(np.float64)


def _vector(name: str, value: ArrayLike, size: int, copy: bool = True) -> np.ndarray:
    # Per sample: a float64 array of the right shape is what real_array would return anyway.
    if type(value) is np.ndarray and value.dtype is _FLOAT64 and value.shape == (size,):
        return value.copy() if copy else value
    array = real_array(name, value, copy=copy, size=size)
    if array.shape != (size,):
        raise InvalidInputError(f"expected {name} of shape ({size},), got shape {array.shape}")
    return array


def _require_finite(**arrays: np.ndarray) -> None:
    for name, array in arrays.items():
        bad = np.flatnonzero(~np.isfinite(array))
        if bad.size:
            raise InvalidInputError(
                f"expected finite values in {name}, got {array[bad[0]]} at index {bad[0]}"
            )


class SampledObserver:
    """Base class: validates samples, keeps the previous one, calls ``_step``.

    Subclasses implement ``_step(q0, dq0, q1, dq1, tau, dt) -> np.ndarray`` from the previous
    sample (q0, dq0), the new one (q1, dq1), the held torque and the interval, using
    ``self._f_hat`` (the estimate at the previous sample). It must not change any state:
    the base class commits the result only once it is known to be finite, so a rejected
    sample leaves the observer untouched. The first sample after construction or ``reset``
    without a sample only primes the observer: it returns the current estimate.
    """

    def __init__(self, model: pin.Model | str, friction: FrictionModel | None = None) -> None:
        model = as_model(model)
        if isinstance(friction, JointFriction) and friction.nv != model.nv:
            raise InvalidInputError(
                f"expected friction for {model.nv} joints, got JointFriction for {friction.nv}"
            )
        if (
            friction is not None
            and not callable(friction)
            and not isinstance(friction, JointFriction)
        ):
            raise InvalidInputError(
                "expected friction as a JointFriction or a callable dq -> tau_f, got"
                f" {type(friction).__name__}"
            )
        self._friction = friction
        self._resist = friction_function(friction)
        self._model = model
        self._data = model.createData()
        self._nq, self._nv = model.nq, model.nv
        self._ones_q, self._ones_v = np.ones(model.nq), np.ones(model.nv)
        self._f_hat = np.zeros(self._nv)
        self._q: np.ndarray | None = None
        self._dq: np.ndarray | None = None

    @property
    def model(self) -> pin.Model:
        """The nominal Pinocchio model (a reference; the observer owns its own Data)."""
        return self._model

    @property
    def estimate(self) -> np.ndarray:
        """A copy of the current estimate of f_dis [N·m], (nv,)."""
        return self._f_hat.copy()

    @property
    def friction(self) -> FrictionModel | None:
        """The known joint friction taken off the torque (module docstring), or ``None``."""
        return self._friction

    @property
    def primed(self) -> bool:
        """Whether a previous sample is held, so the next ``update`` estimates."""
        return self._q is not None

    def reset(
        self,
        q: ArrayLike | None = None,
        dq: ArrayLike | None = None,
        estimate: ArrayLike | None = None,
    ) -> None:
        """Forget the past.

        Args:
            q: optional sample configuration [rad], (nq,), to start from; with ``dq``.
            dq: optional sample velocity [rad/s], (nv,).
            estimate: initial estimate of f_dis [N·m], (nv,); zeros if omitted.
        """
        f_hat = np.zeros(self._nv) if estimate is None else _vector("estimate", estimate, self._nv)
        if (q is None) != (dq is None):
            raise InvalidInputError("expected both q and dq, or neither, to reset from a sample")
        if q is None:
            _require_finite(estimate=f_hat)
        else:
            q, dq = _vector("q", q, self._nq), _vector("dq", dq, self._nv)
            _require_finite(q=q, dq=dq, estimate=f_hat)
            self._require_usable(q, dq, "reset")
        self._f_hat, self._q, self._dq = f_hat, q, dq

    def _usable(self, q: np.ndarray, dq: np.ndarray) -> bool:
        """Whether M(q) and C(q, q̇) q̇ + G(q) are finite (one CRBA and one RNEA)."""
        with np.errstate(all="ignore"):
            mass = pin.crba(self._model, self._data, q)
            bias = pin.nonLinearEffects(self._model, self._data, q, dq)
            return bool(np.isfinite(mass.sum() + bias.sum()))

    def _require_usable(self, q: np.ndarray, dq: np.ndarray, action: str) -> None:
        # Only a sample that is stored is checked: a finite but absurd one (q = 1e200 on a
        # prismatic finger) would otherwise make every later, good sample fail.
        if not self._usable(q, dq):
            raise InvalidInputError(
                f"expected a sample with finite dynamics to {action}, got q = {q.tolist()},"
                f" dq = {dq.tolist()}: M(q) or C(q, dq) dq + G(q) overflows; the state is"
                " unchanged"
            )

    def compile(self) -> bool:
        """Use a compiled update from now on, if this observer has one (loaded now, not at a
        control loop's first sample); returns whether it does. Here: none (``False``)."""
        return False

    def _accept(self) -> None:
        """Hook: commit what the last ``_step`` prepared beyond its estimate (it was finite)."""

    def update(self, q: ArrayLike, dq: ArrayLike, tau: ArrayLike, dt: float) -> np.ndarray:
        """Take a new sample and the torque applied over the interval that just ended.

        Args:
            q: configuration at the new sample t_k+1 [rad or m], (nq,).
            dq: velocity at the new sample [rad/s or m/s], (nv,).
            tau: torque held over [t_k, t_k+1], [N·m], (nv,).
            dt: t_k+1 − t_k [s], > 0.

        Returns:
            The estimate of f_dis at t_k+1 [N·m], (nv,) (a new array).

        Raises:
            InvalidInputError: wrong shape, non-finite value or dt ≤ 0; the state is unchanged.
        """
        q, dq = _vector("q", q, self._nq), _vector("dq", dq, self._nv)
        tau = _vector("tau", tau, self._nv, copy=False)
        try:
            dt = finite_number("dt", dt, "[s]")
        except InvalidInputError as exc:
            raise InvalidInputError(
                f"expected dt as a number of seconds (a finite dt > 0 [s]): {exc}"
            ) from None
        if not dt > 0.0:
            raise InvalidInputError(f"expected a finite dt > 0 [s], got {dt!r}")
        if self._q is None:
            _require_finite(q=q, dq=dq, tau=tau)
            self._require_usable(q, dq, "prime the observer")
            self._q, self._dq = q, dq
            return self._f_hat.copy()
        if self._resist is not None:
            tau = tau - self._resist(self._dq)
        new = self._step(self._q, self._dq, q, dq, tau, dt)
        # Two sums (as dot products with ones, the cheapest reduction) instead of four
        # isfinite passes: NaN or inf in dq or tau always reaches the estimate; q is only
        # stored, so it is checked on its own. Unlike new·new, a sum does not overflow.
        if not math.isfinite(new.dot(self._ones_v) + q.dot(self._ones_q)):
            _require_finite(q=q, dq=dq, tau=tau)
            if not self._usable(self._q, self._dq):
                raise InvalidInputError(
                    "the estimate became non-finite because the STORED previous sample"
                    f" (q = {self._q.tolist()}, dq = {self._dq.tolist()}) gives non-finite"
                    " dynamics, not because of this sample; the state is unchanged: call"
                    " reset() (or reset(q, dq) with a valid sample) to drop it"
                )
            raise InvalidInputError(
                "the estimate became non-finite, so the sample was rejected and the state is"
                f" unchanged (estimate {new.tolist()}); with method='explicit' this is the"
                " divergence that dt*|eig(L)| > 2 causes"
            )
        self._f_hat = new
        self._q, self._dq = q, dq
        self._accept()
        return new.copy()

    def update_unchecked(
        self, q: np.ndarray, dq: np.ndarray, tau: np.ndarray, dt: float
    ) -> np.ndarray:
        """``update`` for a caller that guarantees its samples: float arrays of shapes (nq,),
        (nv,), (nv,), finite, dt > 0, never modified afterwards (they are kept, not copied).

        The simulation engine's inner loop: the same arithmetic as ``update`` without the
        input checks; a non-finite estimate still goes through ``update``, which rejects
        it with its message and leaves the state unchanged. A subclass that overrides
        ``update`` is always run through its ``update``; one with more state to commit
        implements ``_accept`` instead, which both call.

        Returns:
            The estimate at t_k+1 [N·m], (nv,): the observer's own array, not to be modified.
        """
        if self._q is None or type(self).update is not SampledObserver.update:
            return self.update(q, dq, tau, dt)
        held = tau if self._resist is None else tau - self._resist(self._dq)
        new = self._step(self._q, self._dq, q, dq, held, dt)
        if not math.isfinite(new.dot(self._ones_v)):
            return self.update(q, dq, tau, dt)
        self._f_hat, self._q, self._dq = new, q, dq
        self._accept()
        return new

    def _step(
        self,
        q0: np.ndarray,
        dq0: np.ndarray,
        q1: np.ndarray,
        dq1: np.ndarray,
        tau: np.ndarray,
        dt: float,
    ) -> np.ndarray:
        raise NotImplementedError
