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


def test_batch_momentum_at_the_pandas_top_speeds_equals_the_loop():
    # p = M q̇ from RNEA rounds differently from CRBA·q̇, and Δp/dt amplifies that by 1/dt:
    # the margin is smallest where q̇ is largest (3.25 rad/s here, above the Panda's limits).
    model = ndo_pin.load_model("panda_arm")
    t = np.arange(5000) * 1e-3
    low, high = model.lowerPositionLimit, model.upperPositionLimit
    amplitude = 0.9 * (high - low) / 2
    omega = 2.5 / amplitude * (1 + 0.05 * np.arange(7))
    q = (low + high) / 2 + amplitude * np.sin(omega * t[:, None])
    dq = amplitude * omega * np.cos(omega * t[:, None])
    log = ndo_pin.JointLog(
        t=t,
        q=q,
        dq=dq,
        tau=5.0 * np.sin(omega * t[:, None] + 1.0),
        joint_names=synthetic_log(model, 2).joint_names,
    )
    assert np.abs(log.dq).max() > 3.0
    expected = _loop(ndo_pin.MomentumObserver(model, 45.0), log)
    result = estimate(ndo_pin.MomentumObserver(model, 45.0), log)
    np.testing.assert_allclose(result.f_hat, expected, rtol=0, atol=1e-12)
