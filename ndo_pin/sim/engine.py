"""The closed-loop engine: one plant, one controller, any number of observers, one sample stream.

Per control period k (t_k = k·dt, k = 0 … N−1), in this order, so there is no one-step
circularity and every recorded quantity belongs to t_k:

1. sample (q_k, q̇_k) from the plant; the measured velocity is q̇_k + n_k (white noise of
   σ ``velocity_noise``, seeded; n_k = 0 without noise);
2. every observer gets ``update(q_k, q̇_k + n_k, τ_k−1, dt)`` → f̂_k (at k = 0 each is reset
   from the sample and reports its initial estimate);
3. τ_k = controller(k, q_k, q̇_k + n_k), minus f̂_k of the one compensating observer if any;
4. record f_ext(t_k) (contacts), then the plant integrates [t_k, t_k+1] with τ_k held, and
   its first RK4 stage's q̈ (the acceleration just after t_k) gives f_dis(t_k) =
   M q̈ + C q̇ + G − τ_k on the NOMINAL model (one RNEA call, no second ABA).

Everything is checked before the loop, so the loop itself checks only that the plant state
stayed finite (once per period, a single sum).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np
import pinocchio as pin

from ndo_pin.errors import InvalidInputError
from ndo_pin.observers.base import DisturbanceObserver

__all__ = ["Controller", "LoopPlant", "LoopRecord", "run_loop", "sample_count"]

Controller = Callable[[int, np.ndarray, np.ndarray], np.ndarray]
"""(k, q_k [rad] (nq,), measured q̇_k [rad/s] (nv,)) -> τ_k [N·m] (nv,), uncompensated."""


class LoopPlant(Protocol):
    """What the engine needs of a plant (``sim.Plant``, ``sim.MujocoPlant``)."""

    @property
    def nominal(self) -> pin.Model: ...

    @property
    def state(self) -> tuple[np.ndarray, np.ndarray]: ...

    @property
    def contacts(self) -> tuple: ...

    def external_torque(self) -> np.ndarray: ...

    def advance(self, tau: np.ndarray, dt: float) -> np.ndarray: ...


def sample_count(duration: float, dt: float) -> int:
    """Samples of a run: t_k = k·dt for k = 0 … N−1 with t_N−1 ≤ duration (to 1e-9 periods).

    Raises:
        InvalidInputError: dt ≤ 0, or a duration shorter than one period.
    """
    if not (math.isfinite(dt) and dt > 0.0 and math.isfinite(duration)):
        raise InvalidInputError(
            f"expected a finite dt > 0 and duration [s], got {dt!r}, {duration!r}"
        )
    count = math.floor(duration / dt + 1e-9) + 1
    if count < 2:
        raise InvalidInputError(f"expected a duration of at least one period {dt}, got {duration}")
    return count


@dataclass(frozen=True, eq=False)
class LoopRecord:
    """The samples of one run at t_k = k·dt.

    Attributes:
        time: t_k [s], (N,).
        q: configuration q_k [rad], (N, nq).
        dq: true velocity q̇_k [rad/s], (N, nv).
        dq_measured: q̇_k + n_k as the controller and observers read it [rad/s], (N, nv).
        tau: motor torque held over [t_k, t_k+1], [N·m], (N, nv).
        f_dis: true disturbance at t_k as the nominal model sees it [N·m], (N, nv).
        f_ext: the contacts' part of it, Σ J_fᵀ w_f at (q_k, t_k) [N·m], (N, nv).
        estimates: per observer, in the order given, f̂_k [N·m], each (N, nv).
    """

    time: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    dq_measured: np.ndarray
    tau: np.ndarray
    f_dis: np.ndarray
    f_ext: np.ndarray
    estimates: tuple[np.ndarray, ...]


def run_loop(
    plant: LoopPlant,
    controller: Controller,
    observers: Sequence[DisturbanceObserver],
    count: int,
    dt: float,
    compensate: int | None = None,
    velocity_noise: float = 0.0,
    seed: int = 0,
) -> LoopRecord:
    """Run the closed loop from the plant's current state for ``count`` samples.

    Args:
        plant: the true robot, already reset to the initial state.
        controller: the control law (``Controller``).
        observers: observers on the plant's nominal model; each is reset from sample 0.
        count: number of samples N, ≥ 2 (``sample_count``).
        dt: control and sampling period [s], > 0.
        compensate: index in ``observers`` of the one whose f̂ is subtracted; ``None``.
        velocity_noise: σ of the white noise on the measured q̇ [rad/s], ≥ 0.
        seed: seed of the noise (drawn as one (N, nv) block, so any N gives a prefix).

    Raises:
        InvalidInputError: bad arguments, or the plant state became non-finite.
    """
    nominal = plant.nominal
    nq, nv = nominal.nq, nominal.nv
    if not (isinstance(count, int) and count >= 2 and dt > 0.0 and velocity_noise >= 0.0):
        raise InvalidInputError(
            f"expected count >= 2, dt > 0 and velocity_noise >= 0, got {count!r}, {dt!r},"
            f" {velocity_noise!r}"
        )
    if compensate is not None and not 0 <= compensate < len(observers):
        raise InvalidInputError(
            f"expected the compensating observer's index in [0, {len(observers)}), got"
            f" {compensate!r}"
        )
    noise = (
        np.random.default_rng(seed).normal(0.0, velocity_noise, (count, nv))
        if velocity_noise > 0.0
        else None
    )
    # Fresh arrays from the plant and the controller (never modified later) are collected
    # in lists and stacked once; estimates are copied into their rows.
    qs, dqs, measured_log, taus, f_dis = [], [], [], [], []
    f_ext = np.zeros((count, nv))
    estimates = tuple(np.empty((count, nv)) for _ in observers)
    # SampledObserver's update_unchecked skips the input checks the engine has made.
    pairs = tuple(
        (observer, getattr(observer, "update_unchecked", observer.update), log)
        for observer, log in zip(observers, estimates, strict=True)
    )
    data, rnea, advance = nominal.createData(), pin.rnea, plant.advance
    contacts = bool(plant.contacts)
    ones_q, ones_v = np.ones(nq), np.ones(nv)
    tau = None
    for k in range(count):
        q, dq = plant.state
        if k and not math.isfinite(q.dot(ones_q) + dq.dot(ones_v)):
            raise InvalidInputError(
                f"the plant state became non-finite at t = {k * dt:.6g} s (q {q.tolist()}, dq"
                f" {dq.tolist()}); the torque or the step is too large"
            )
        measured = dq if noise is None else dq + noise[k]
        if k == 0:
            for observer, _, log in pairs:
                observer.reset(q, measured)
                log[0] = observer.estimate
        else:
            for _, update, log in pairs:
                log[k] = update(q, measured, tau, dt)
        tau = controller(k, q, measured)
        if compensate is not None:
            tau = tau - estimates[compensate][k]
        qs.append(q)
        dqs.append(dq)
        taus.append(tau)
        if noise is not None:
            measured_log.append(measured)
        if contacts:
            f_ext[k] = plant.external_torque()
        f_dis.append(rnea(nominal, data, q, dq, advance(tau, dt)) - tau)
    q_log, dq_log, tau_log, f_dis = (np.array(x) for x in (qs, dqs, taus, f_dis))
    dqm_log = dq_log if noise is None else np.array(measured_log)
    for array in (q_log, dq_log, dqm_log, tau_log, f_dis, f_ext, *estimates):
        array.flags.writeable = False
    time = np.arange(count) * dt
    time.flags.writeable = False
    return LoopRecord(time, q_log, dq_log, dqm_log, tau_log, f_dis, f_ext, estimates)
