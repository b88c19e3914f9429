"""``estimate``'s fast path for the momentum-balance observers (sliding-mode, Kalman,
filtered dynamics): the same numbers as their ``update`` loop, faster.

p = M q̇ and β = Cᵀq̇ − G of a whole chunk come from the batched RNEA as for the momentum
observer (``batch._momentum``), f̄ of every interval from them in one NumPy expression (the
observers' own, row-wise), and the filter runs over the rows in the observers' compiled
kernels (``ndo_pin.observers.balance_step``). The observer is then left in the loop's final
state. p by RNEA and by CRBA·q̇ round differently, so the two agree to rounding (tested to
1e-9 N·m, tests/test_observer_family.py).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ndo_pin.observers.filtered import FilteredDynamicsObserver
from ndo_pin.observers.kalman import KalmanDisturbanceObserver
from ndo_pin.observers.sliding_mode import SlidingModeObserver

__all__ = ["FAMILY_PATHS", "balance_rows", "momentum_terms"]


def momentum_terms(stream, q: np.ndarray, dq: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """p = M q̇ and β = Cᵀq̇ − G [N·m·s, N·m] of a chunk's samples, (m, nv) each, the RNEA
    batched: with v = 0 and a = q̇, RNEA is M q̇ + G, so on a copy of the model without
    gravity it is p, and RNEA(q, 0, 0) is G. Only C(q, q̇) is formed sample by sample."""
    from ndo_pin.estimation import kernels  # numba: imported only when used

    if getattr(stream, "weightless", None) is None:
        weightless = pin.Model(stream.model)
        weightless.gravity = pin.Motion.Zero()
        stream.weightless = pin.ModelPool(weightless, stream.threads)
    zeros = np.zeros_like(dq)
    momentum = kernels.rnea_batch(stream.weightless, stream.threads, q, zeros, dq)
    gravity = kernels.rnea_batch(stream.pool, stream.threads, q, zeros, zeros)
    coriolis = kernels.coriolis_matrices(stream.model, stream.data, q, dq)
    beta = kernels.transposed_products(coriolis, dq, np.empty_like(dq)) - gravity
    return momentum, beta


def balance_rows(stream, q: np.ndarray, dq: np.ndarray, held: np.ndarray, dts: np.ndarray):
    """f̄ of every interval of the chunk [N·m], (m − 1, nv)."""
    momentum, beta = momentum_terms(stream, q, dq)
    inverse = (1.0 / dts)[:, None]
    return (momentum[1:] - momentum[:-1]) * inverse - held - 0.5 * (beta[:-1] + beta[1:])


def _smo(stream, q, dq, held, dts, out):
    from ndo_pin.observers.balance_step import smo_rows

    observer = stream.observer
    gains = np.array([observer.gains[name] for name in ("T1", "T2", "S1", "S2")])
    mean = balance_rows(stream, q, dq, held, dts)
    _, error = smo_rows(mean, dts, observer.estimate, observer.momentum_error, gains, out)
    stream.resume = lambda q1, dq1: observer.reset(q1, dq1, out[-1], momentum_error=error)


def _kalman(stream, q, dq, held, dts, out):
    from ndo_pin.estimation import kernels
    from ndo_pin.observers.balance_step import kalman_rows

    observer = stream.observer
    mean = balance_rows(stream, q, dq, held, dts)
    steady = observer.steady
    masses = (
        np.zeros((1, 1, 1)) if steady else kernels.mass_matrices(stream.model, stream.data, q[1:])
    )
    params = np.array([observer.velocity_noise**2, observer.rate, *observer.steady_gain])
    covariance = observer.covariance
    rows = np.array([covariance[:, 0, 0], covariance[:, 0, 1], covariance[:, 1, 1]])
    _, error, rows = kalman_rows(
        mean, dts, masses, observer.estimate, observer.momentum_error, rows, params, steady, out
    )
    stream.resume = lambda q1, dq1: observer._resume(q1, dq1, out[-1], error, rows)


def _fdo(stream, q, dq, held, dts, out):
    from ndo_pin.observers.balance_step import fdo_rows

    observer = stream.observer
    mean = balance_rows(stream, q, dq, held, dts)
    fdo_rows(mean, dts, observer.estimate, np.ascontiguousarray(observer.bandwidth), out)
    stream.resume = lambda q1, dq1: observer.reset(q1, dq1, out[-1])


FAMILY_PATHS = {
    SlidingModeObserver: _smo,
    KalmanDisturbanceObserver: _kalman,
    FilteredDynamicsObserver: _fdo,
}
"""class -> fast path (``batch._fast_path``); subclasses run the loop."""
