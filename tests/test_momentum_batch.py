"""The momentum observer's batch path forms p = M q̇ and β = Cᵀq̇ − G by batched RNEA
(p on a gravity-free copy of the model): the loop's numbers also where the model has rotor
inertias and a gravity that is not along −z."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

import ndo_pin
from ndo_pin.bench.batch import synthetic_log
from ndo_pin.estimation import estimate


def _loop(observer, log):
    observer.reset(log.q[0], log.dq[0])
    out = [observer.estimate]
    for k in range(1, len(log)):
        out.append(observer.update(log.q[k], log.dq[k], log.tau[k - 1], log.t[k] - log.t[k - 1]))
    return np.array(out)


def test_batch_momentum_with_armature_and_tilted_gravity_equals_the_loop():
    model = pin.Model(ndo_pin.load_model("panda_arm"))
    model.armature[:] = [0.3, 0.3, 0.3, 0.3, 0.1, 0.1, 0.1]  # kg·m²
    model.gravity = pin.Motion(np.array([1.5, -2.0, -9.5]), np.zeros(3))
    log = synthetic_log(model, 1500)
    gain = [45.0, 40, 35, 30, 25, 20, 60]
    expected = _loop(ndo_pin.MomentumObserver(model, gain), log)
    observer = ndo_pin.MomentumObserver(model, gain)
    result = estimate(observer, log, chunk_size=700)
    np.testing.assert_allclose(result.f_hat, expected, rtol=0, atol=1e-12)
    np.testing.assert_allclose(observer.estimate, expected[-1], rtol=0, atol=1e-12)
    # the model's gravity and rotors did enter: the plain Panda's estimate is far off
    plain = estimate(ndo_pin.MomentumObserver(ndo_pin.load_model("panda_arm"), gain), log)
    assert np.abs(plain.f_hat - result.f_hat).max() > 1.0
    assert model.gravity.linear[0] == 1.5  # the batch path left the caller's model alone
