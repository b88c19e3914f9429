"""The momentum observer's update with a diagonal K, compiled (numba): one call per sample.

``MomentumObserver.compile()`` switches its ``_step`` to :func:`momentum_update`. The
arithmetic is that of ``MomentumObserver._step`` and of the batch path's
``ndo_pin.estimation.kernels.momentum_filter``, in the same order; only p = M q̇ and
Cᵀq̇ are summed in a plain loop instead of by BLAS, so the estimates agree to rounding
(tests/test_momentum_compiled.py: 1e-12 N·m). It exists for a robot's 1 kHz loop
(``ndo_pin.live``): the NumPy version makes about a dozen small array operations a sample,
and in a callback that runs cold once a millisecond each costs several microseconds;
here they are one call (docs/live.md, "What a cycle costs").

Imported only by ``compile()``: importing numba takes a noticeable fraction of a second.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["momentum_update"]


@njit(cache=True)
def momentum_update(M, C, G, dq, tau, dt, buffers, before):  # pragma: no cover - compiled
    """One update: slot ``1 − before`` of ``buffers`` from slot ``before`` and the new
    sample's rigid-body terms (few arguments: each one costs a cold call microseconds).

    Args:
        M: M(q_k+1) [kg·m²], (nv, nv); C: C(q_k+1, q̇_k+1) [N·m·s], (nv, nv); G: G(q_k+1)
            [N·m], (nv,): the new sample's terms (Pinocchio's CRBA, Coriolis matrix, gravity).
        dq: q̇_k+1 [rad/s], (nv,); tau: the torque held over the interval [N·m], (nv,).
        dt: the interval [s], > 0.
        buffers: (2, 4, nv): per slot the rows p [N·m·s], β [N·m], r [N·m] of a sample and
            K's diagonal [1/s]; slot ``before`` holds the previous sample's.
        before: 0 or 1.
    """
    n = dq.shape[0]
    inverse = 1.0 / dt
    old = buffers[before]
    new = buffers[1 - before]
    for i in range(n):
        momentum = 0.0
        beta = 0.0
        for j in range(n):
            momentum += M[i, j] * dq[j]
            beta += C[j, i] * dq[j]
        beta -= G[i]
        new[0, i] = momentum
        new[1, i] = beta
        mean = (momentum - old[0, i]) * inverse - tau[i]
        mean -= 0.5 * (old[1, i] + beta)
        new[2, i] = mean + np.exp(-dt * old[3, i]) * (old[2, i] - mean)
