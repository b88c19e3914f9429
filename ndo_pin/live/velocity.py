"""A causal velocity estimate for noisy q̇: what the live observer can use instead of it.

Offline, velocities are smoothed without delay (a zero-phase filter looks at the future,
docs/logs.md). In the loop only the past exists, so every smoothing delays the velocity;
the filter here states its delay. Two kinds, both from samples ≤ k only and per-sample dt:

``cutoff=ω`` [rad/s]: a first-order low-pass of the measured q̇ with the exact pole
    exp(−ω dt_k): v_k = v_k−1 + (1 − e^(−ω dt_k)) (q̇_k − v_k−1), v_0 = q̇_0. A velocity
    ramp comes out late by ``delay(dt)`` = dt/(e^(ω dt) − 1) = 1/ω − dt/2 + O(ω dt²) [s]
    (constant dt); noise of bandwidth ≫ ω is cut by about ω dt/2 in variance.
``window=n``: the least-squares slope of q over the last n samples at their own stamps (a
    causal Savitzky–Golay differentiator of degree 1), v_k = Σ (t_i − t̄) q_i / Σ (t_i − t̄)²:
    exact at constant velocity; under constant acceleration it is the velocity at the
    window's mean stamp t̄, so the delay is t_k − t̄ = (n − 1)/2 · dt (uniform dt). It does
    not use the measured q̇ (only at the first sample, where one position has no slope);
    while fewer than n samples are seen it fits those it has. Needs nq = nv.

A filter belongs to one estimator (``LiveEstimator`` calls ``reset``); ``update`` writes into
a given array and allocates nothing.
"""

from __future__ import annotations

import math

import numpy as np

from ndo_pin.checks import finite_number, integer
from ndo_pin.errors import InvalidInputError

__all__ = ["CausalVelocityFilter"]


class CausalVelocityFilter:
    """A causal low-pass of q̇ (``cutoff``) or slope of q (``window``); give exactly one.

    Args:
        cutoff: ω, the low-pass corner [rad/s], > 0.
        window: n, samples in the slope's window, ≥ 2.

    Raises:
        InvalidInputError: neither or both given, or a value out of range.
    """

    def __init__(self, *, cutoff: float | None = None, window: int | None = None) -> None:
        if (cutoff is None) == (window is None):
            raise InvalidInputError(
                "expected exactly one of cutoff= (a low-pass of dq [rad/s]) or window= (the"
                f" slope of q over n samples), got cutoff={cutoff!r}, window={window!r}"
            )
        if cutoff is not None:
            cutoff = finite_number("cutoff", cutoff, "[rad/s]")
            if not cutoff > 0.0:
                raise InvalidInputError(f"expected cutoff > 0 [rad/s], got {cutoff!r}")
        self._cutoff = cutoff
        self._window = None if window is None else integer("window", window, low=2)
        self._count = 0

    @property
    def cutoff(self) -> float | None:
        """ω [rad/s] of the low-pass, or ``None``."""
        return self._cutoff

    @property
    def window(self) -> int | None:
        """n, the slope's window [samples], or ``None``."""
        return self._window

    def delay(self, dt: float) -> float:
        """The delay of a velocity ramp at a constant sample period ``dt`` [s] (module
        docstring): dt/(e^(ω dt) − 1) for the low-pass, (n − 1)/2 · dt for the slope."""
        dt = finite_number("dt", dt, "[s]")
        if not dt > 0.0:
            raise InvalidInputError(f"expected dt > 0 [s], got {dt!r}")
        if self._window is not None:
            return 0.5 * (self._window - 1) * dt
        return dt / math.expm1(self._cutoff * dt)

    def settings(self) -> dict[str, float | int | None]:
        """``{"cutoff": ω, "window": n}``, one of them ``None``."""
        return {"cutoff": self._cutoff, "window": self._window}

    def reset(self, nq: int, nv: int) -> None:
        """Allocate the state for nq positions and nv velocities; forget every sample."""
        if self._window is not None and nq != nv:
            raise InvalidInputError(
                f"expected nq = nv for the slope of q (window=), got nq = {nq}, nv = {nv}:"
                " use cutoff= on a model with continuous joints"
            )
        n = self._window or 1
        self._stamps, self._positions = np.zeros(n), np.zeros((n, nq))
        self._centred, self._state = np.zeros(n), np.zeros(nv)
        self._t0, self._count = 0.0, 0

    def update(self, t: float, q: np.ndarray, dq: np.ndarray, out: np.ndarray) -> None:
        """Take sample k (t [s], q (nq,), measured q̇ (nv,)); write v_k into ``out`` (nv,).

        The caller guarantees finite inputs of the right shapes and increasing t.
        """
        count, self._count = self._count, self._count + 1
        if self._window is None:
            state = self._state
            if count == 0:
                state[:] = dq
            else:
                blend = -math.expm1(-self._cutoff * (t - self._last))
                np.subtract(dq, state, out=out)
                out *= blend
                state += out
            self._last = t
            out[:] = state
            return
        if count == 0:
            self._t0 = t
            out[:] = dq
        slot = count % self._window
        self._stamps[slot] = t - self._t0  # small numbers: the centring loses no digits
        self._positions[slot] = q
        if count == 0:
            return
        if count + 1 < self._window:  # warm-up: fit the samples seen so far
            stamps, positions = self._stamps[: count + 1], self._positions[: count + 1]
            centred = stamps - stamps.mean()
            np.dot(centred, positions, out=out)
            out *= 1.0 / centred.dot(centred)
            return
        centred = self._centred
        np.subtract(self._stamps, self._stamps.mean(), out=centred)
        np.dot(centred, self._positions, out=out)  # Σ (t_i − t̄) q_i: t̄ q̄ cancels
        out *= 1.0 / centred.dot(centred)
