"""The issue-18 reproducer: arm3r on a 3 s, 1 kHz multi-sine, τ = RNEA(q, q̇, q̈) exactly."""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import pinocchio as pin

import ndo_pin


@lru_cache(maxsize=1)
def arm3r_sines() -> tuple:
    """(model, t [s] (N,), q [rad] (N, 3), q̇ [rad/s] (N, 3), τ [N·m] (N, 3), joint names);
    the arrays are read-only (shared by the tests that take them)."""
    model = ndo_pin.load_model("arm3r")
    data = model.createData()
    t = np.arange(0.0, 3.0, 1e-3)
    w = 2 * np.pi * np.array([0.5, 0.7, 1.1])
    q = 0.5 * np.sin(np.outer(t, w))
    dq = 0.5 * w * np.cos(np.outer(t, w))
    ddq = -0.5 * w**2 * np.sin(np.outer(t, w))
    tau = np.array([pin.rnea(model, data, q[k], dq[k], ddq[k]) for k in range(len(t))])
    for array in (t, q, dq, tau):
        array.setflags(write=False)
    return model, t, q, dq, tau, tuple(model.names[1:])
