"""Run an observer over a whole log: the same numbers as the ``update`` loop, faster.

``estimate(observer, log)`` resets the observer at the log's first sample and feeds it every
later sample with the torque of the interval before, tau[k−1] held over [t[k−1], t[k]],
dt = t[k] − t[k−1] per sample. Where the observer has a fast path (the NDO's momentum and
implicit steps, the momentum observer with a diagonal K, the DOB), the rigid-body terms of a
whole chunk are computed at once and only the small filter runs sample by sample, compiled;
elsewhere (the NDO's explicit step, other observers) it is the loop itself. Both give the
loop's numbers (tested to 1e-12 N·m) and leave the observer in the loop's final state, so a
log read in pieces (``estimate_chunks``) gives the same estimate as the whole log. Why
the two agree, and the timing convention: docs/logs.md.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Iterator

import numpy as np
import pinocchio as pin

from ndo_pin.checks import integer
from ndo_pin.errors import InvalidInputError, LogError
from ndo_pin.estimation.family_batch import FAMILY_PATHS, momentum_terms
from ndo_pin.estimation.result import Estimate, observer_settings
from ndo_pin.friction import friction_torque
from ndo_pin.logs.drive_gains import require_torques
from ndo_pin.logs.joint_log import JointLog
from ndo_pin.logs.model_order import configuration
from ndo_pin.observers.base import DisturbanceObserver
from ndo_pin.observers.linear_dob import LinearDisturbanceObserver
from ndo_pin.observers.momentum import MomentumObserver
from ndo_pin.observers.nonlinear import NonlinearDisturbanceObserver

__all__ = ["CHUNK", "estimate", "estimate_chunks"]

CHUNK = 16384
"""Samples per chunk: the mass matrices of one chunk take CHUNK·nv² doubles (6 MB at nv = 7)."""
MAX_THREADS = 256
"""Threads of the batched RNEA at most: each holds a copy of the model and its data."""


class _Stream:
    """The observer and the last sample seen, carried from one chunk to the next."""

    def __init__(self, observer: DisturbanceObserver, threads: int | None) -> None:
        if not isinstance(observer, DisturbanceObserver):
            raise InvalidInputError(
                f"expected an observer with model, estimate, update and reset, got {observer!r}"
            )
        self.observer, self.model = observer, observer.model
        self.friction = getattr(observer, "friction", None)
        self.kind = _fast_path(observer)
        if threads is None:
            self.threads = max(1, min(2, os.cpu_count() or 1))
        else:
            self.threads = integer("threads", threads, 1, MAX_THREADS)
        if self.kind is not None:
            self.pool = pin.ModelPool(self.model, self.threads)
            self.data = self.model.createData()
        self.last: tuple[np.ndarray, np.ndarray, np.ndarray, float] | None = None

    def feed(self, t: np.ndarray, q: np.ndarray, dq: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """The estimates at the samples t (m,); q is Pinocchio's configuration (m, nq)."""
        out = np.empty((len(t), self.model.nv))
        if self.last is None:
            self.observer.reset(q[0], dq[0])
            out[0] = self._shaped(self.observer.estimate, "estimate", t[0])
            first = 1
        else:
            q0, dq0, tau0, t0 = self.last
            q, dq = np.vstack([q0, q]), np.vstack([dq0, dq])
            tau, t = np.vstack([tau0, tau]), np.concatenate([[t0], t])
            first = 0
        held, dts = tau[:-1], np.diff(t)
        if self.kind is None:
            update, shaped = self.observer.update, self._shaped
            for k in range(len(dts)):
                out[first + k] = shaped(
                    update(q[k + 1], dq[k + 1], held[k], dts[k]), "update", t[k + 1]
                )
            _finite(out[first:], t[1:], f"{type(self.observer).__name__}.update")
        elif len(dts):
            if self.friction is not None:  # as the observer does: τ − τ_f(q̇) at t_k
                held = held - friction_torque(self.friction, dq[:-1])
            self.kind(self, q, dq, np.ascontiguousarray(held), dts, out[first:])
            bad = np.flatnonzero(~np.all(np.isfinite(out[first:]), axis=1))
            if bad.size:
                raise InvalidInputError(
                    f"the estimate became non-finite at t = {t[bad[0] + 1]!r} s; the observer"
                    " is left at its state before this chunk"
                )
            self._commit(q[-1], dq[-1], out[-1])
        self.last = (q[-1].copy(), dq[-1].copy(), tau[-1].copy(), float(t[-1]))
        return out

    def _shaped(self, value: object, what: str, t: float) -> np.ndarray:
        """``value`` as f̂ (nv,), or an error naming the observer's method that gave it."""
        try:
            value = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            value = np.asarray(value, dtype=object)
        if value.shape != (self.model.nv,) or value.dtype == object:
            raise InvalidInputError(
                f"expected {type(self.observer).__name__}.{what} to give f̂ as {self.model.nv}"
                f" real numbers, shape ({self.model.nv},) [N·m] (the model's nv), got"
                f" {value.dtype} of shape {value.shape} at t = {float(t)!r} s"
            )
        return value

    def _commit(self, q: np.ndarray, dq: np.ndarray, f_hat: np.ndarray) -> None:
        resume = getattr(self, "resume", None)
        if resume is not None:  # the momentum-balance family's state (``family_batch``)
            resume(q, dq)
            return
        stages = getattr(self, "stages", None)
        if stages is None:
            self.observer.reset(q, dq, estimate=f_hat)
        else:  # the DOB's filter state beyond its output
            self.observer.reset(q, dq, stages=stages)


def _ndo_momentum(stream, q, dq, held, dts, out):
    from ndo_pin.estimation import kernels  # numba: imported only when used

    acceleration = (dq[1:] - dq[:-1]) * (1.0 / dts)[:, None]
    balance = kernels.rnea_batch(stream.pool, stream.threads, q[:-1], dq[:-1], acceleration)
    mass = kernels.mass_matrices(stream.model, stream.data, q[:-1])
    gain = np.ascontiguousarray(stream.observer.gain)
    f0 = stream.observer.estimate
    _check(kernels.ndo_momentum_filter(balance - held, mass, dts, gain, f0, out), dts)


def _ndo_implicit(stream, q, dq, held, dts, out):
    from ndo_pin.estimation import kernels  # numba: imported only when used

    zeros = np.zeros_like(dq[:-1])
    effects = kernels.rnea_batch(stream.pool, stream.threads, q[:-1], dq[:-1], zeros)
    mass = kernels.mass_matrices(stream.model, stream.data, q[:-1])
    gain = np.ascontiguousarray(stream.observer.gain)
    f0 = stream.observer.estimate
    _check(kernels.ndo_implicit_filter(effects - held, mass, dq, dts, gain, f0, out), dts)


def _finite(out: np.ndarray, t: np.ndarray, source: str) -> None:
    """Refuse NaN/inf rows of ``out`` (an observer subclass may return them from ``update``)."""
    bad = np.flatnonzero(~np.all(np.isfinite(out), axis=1))
    if bad.size:
        raise InvalidInputError(
            f"expected finite estimates from {source}, got {out[bad[0]].tolist()} at"
            f" t = {float(t[bad[0]])!r} s"
        )


def _check(singular: int, dts: np.ndarray) -> None:
    if singular >= 0:
        raise InvalidInputError(
            f"M + dt·Y is singular at interval {singular} (dt = {dts[singular]!r} s); the"
            " observer is left at its state before this chunk"
        )


def _momentum(stream, q, dq, held, dts, out):
    """p = M q̇ and β = Cᵀq̇ − G of ``momentum_terms`` with the RNEA batched: with v = 0
    and a = q̇, RNEA is M q̇ + G, so on a copy of the model without gravity it is p, and
    RNEA(q, 0, 0) is G. Only C(q, q̇) is formed sample by sample (one Pinocchio call)."""
    from ndo_pin.estimation import kernels  # numba: imported only when used

    momentum, beta = momentum_terms(stream, q, dq)
    rates = np.ascontiguousarray(np.diag(stream.observer.gain))
    kernels.momentum_filter(momentum, beta, held, dts, rates, stream.observer.estimate, out)


def _lowpass(stream, q, dq, held, dts, out):
    from ndo_pin.estimation import kernels  # numba: imported only when used

    observer = stream.observer
    acceleration = (dq[1:] - dq[:-1]) * (1.0 / dts)[:, None]
    if observer.nominal == "rigid_body":
        balance = kernels.rnea_batch(stream.pool, stream.threads, q[:-1], dq[:-1], acceleration)
    else:
        balance = observer.nominal_inertia * acceleration
    stages = np.ascontiguousarray(observer.stages)
    stream.stages = kernels.lowpass_filter(balance - held, dts, observer.bandwidth, stages, out)


def _fast_path(observer):
    kind = type(observer)
    if kind is NonlinearDisturbanceObserver:
        return {"momentum": _ndo_momentum, "implicit": _ndo_implicit}.get(observer.method)
    if kind is MomentumObserver:
        gain = observer.gain
        return _momentum if np.array_equal(gain, np.diag(np.diag(gain))) else None
    if kind is LinearDisturbanceObserver:
        return _lowpass
    return FAMILY_PATHS.get(kind)


def _joint_log(log: object, observer: object) -> JointLog:
    """``log`` if it is a JointLog; the message says the order when the two are swapped."""
    if isinstance(log, DisturbanceObserver) and isinstance(observer, JointLog):
        raise InvalidInputError(
            "expected estimate(observer, log), the observer first; got the log first"
        )
    if not isinstance(log, JointLog):
        raise InvalidInputError(
            "expected log as a JointLog (ndo_pin.logs.read_log(path) or"
            f" JointLog.from_arrays(...)), got {type(log).__name__}"
        )
    return log


def _arrays(log: JointLog, model: pin.Model):
    require_torques(log, "estimate")
    log = log.for_model(model)
    if log.dq is None:
        raise LogError(
            f"{log.source}: the log has no velocities; make them with"
            " log.with_velocity_from_positions()"
        )
    return log, configuration(model, log.q)


def estimate(
    observer: DisturbanceObserver,
    log: JointLog,
    *,
    chunk_size: int = CHUNK,
    threads: int | None = None,
) -> Estimate:
    """The observer's estimate at every sample of the log, as the ``update`` loop gives it.

    Args:
        observer: any observer (``DisturbanceObserver``); it is reset at the first sample
            and left in the state after the last one.
        log: the samples; its joints are matched to the observer's model by name
            (``log.for_model``), and it needs velocities.
        chunk_size: samples per chunk (memory O(chunk_size·nv²) on top of the O(N·nv) result).
        threads: threads for the batched RNEA; ``min(2, cpu_count)`` if omitted.

    Returns:
        An :class:`Estimate` (N samples).

    Raises:
        LogError: fewer than two samples, joints that do not match, no velocities.
        InvalidInputError: not an observer or not a log (or the two swapped), ``chunk_size``
            not an integer >= 1, ``threads`` not None or an integer from 1 to
            ``MAX_THREADS``, or an estimate that became non-finite.
    """
    log = _joint_log(log, observer)
    if len(log) < 2:
        raise LogError(f"{log.source}: expected at least two samples, got {len(log)}")
    chunk_size = integer("chunk_size", chunk_size, 1)
    stream = _Stream(observer, threads)
    log, q = _arrays(log, stream.model)
    f_hat = np.empty((len(log), stream.model.nv))
    for start in range(0, len(log), chunk_size):
        stop = start + chunk_size
        f_hat[start:stop] = stream.feed(
            log.t[start:stop], q[start:stop], log.dq[start:stop], log.tau[start:stop]
        )
    return Estimate(
        log.t.copy(), f_hat, log.joint_names, type(observer).__name__, observer_settings(observer)
    )


def estimate_chunks(
    observer: DisturbanceObserver, logs: Iterable[JointLog], *, threads: int | None = None
) -> Iterator[Estimate]:
    """Estimates for consecutive pieces of one long log (a log bigger than memory).

    The observer is reset at the first piece's first sample; each later piece continues
    from the last sample of the one before (its torque held until the piece's first stamp),
    so the concatenated estimates equal ``estimate`` on the whole log.

    Raises:
        LogError: a piece that does not start after the previous one ends, or as ``estimate``.
    """
    stream = _Stream(observer, threads)
    for log in logs:
        log, q = _arrays(_joint_log(log, observer), stream.model)
        if stream.last is not None and log.t[0] <= stream.last[3]:
            raise LogError(
                f"{log.source}: expected the piece to start after {stream.last[3]!r} s,"
                f" got {log.t[0]!r} s"
            )
        f_hat = stream.feed(log.t, q, log.dq, log.tau)
        settings = observer_settings(observer)
        yield Estimate(log.t.copy(), f_hat, log.joint_names, type(observer).__name__, settings)
