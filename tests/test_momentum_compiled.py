"""The momentum observer's compiled update (``MomentumObserver.compile``): the NumPy update's
numbers, and the same state rules (a rejected sample changes nothing, reset starts over)."""

from __future__ import annotations

import numpy as np
import pytest
from _robots import panda
from numpy.testing import assert_allclose

import ndo_pin
from ndo_pin.errors import InvalidInputError

DT = 1e-3  # [s]


def _samples(model, n: int, seed: int):
    """A smooth random motion with a jittered period and a noisy torque (seeded)."""
    rng = np.random.default_rng(seed)
    t = np.cumsum(DT * (1.0 + 0.05 * rng.standard_normal(n)))
    phase = rng.uniform(0, 2 * np.pi, model.nv)
    q = 0.4 * np.sin(3.0 * t[:, None] + phase)
    dq = 1.2 * np.cos(3.0 * t[:, None] + phase) + 1e-3 * rng.standard_normal((n, model.nv))
    tau = 5.0 * rng.standard_normal((n, model.nv))
    return np.diff(t, prepend=t[0] - DT), q, dq, tau


def _run(observer, dts, q, dq, tau, unchecked: bool):
    observer.reset(q[0], dq[0])
    update = observer.update_unchecked if unchecked else observer.update
    return np.array([update(q[k], dq[k], tau[k - 1], dts[k]).copy() for k in range(1, len(q))])


@pytest.mark.parametrize("gain", [45.0, [20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0]])
def test_compiled_update_equals_the_numpy_update(gain):
    model = panda()
    dts, q, dq, tau = _samples(model, 600, seed=3)
    reference = _run(ndo_pin.MomentumObserver(model, gain), dts, q, dq, tau, unchecked=False)
    compiled = ndo_pin.MomentumObserver(model, gain)
    assert compiled.compile()
    assert_allclose(_run(compiled, dts, q, dq, tau, unchecked=True), reference, rtol=0, atol=1e-10)
    assert_allclose(_run(compiled, dts, q, dq, tau, unchecked=False), reference, rtol=0, atol=1e-10)
    assert np.abs(reference).max() > 1.0  # the estimates are not trivially zero


def test_a_full_gain_matrix_stays_in_numpy():
    model = ndo_pin.load_model("arm3r")
    gain = np.array([[40.0, 5.0, 0.0], [5.0, 40.0, 0.0], [0.0, 0.0, 40.0]])
    assert not ndo_pin.MomentumObserver(model, gain).compile()


def test_a_rejected_sample_leaves_the_compiled_state_unchanged():
    model = panda()
    dts, q, dq, tau = _samples(model, 40, seed=5)
    reference = _run(ndo_pin.MomentumObserver(model, 45.0), dts, q, dq, tau, unchecked=False)
    observer = ndo_pin.MomentumObserver(model, 45.0)
    observer.compile()
    observer.reset(q[0], dq[0])
    out = []
    for k in range(1, len(q)):
        if k in (7, 8, 20):  # a NaN velocity, then an interval that overflows 1/dt: refused
            before = observer.estimate
            bad_dq = dq[k].copy()
            bad_dq[2] = np.nan
            with pytest.raises(InvalidInputError, match="expected finite values in dq"):
                observer.update_unchecked(q[k], bad_dq, tau[k - 1], dts[k])
            with pytest.raises(InvalidInputError, match="non-finite"):
                observer.update(q[k], dq[k], tau[k - 1], 1e-320)
            assert_allclose(observer.estimate, before, rtol=0, atol=0)
        out.append(observer.update_unchecked(q[k], dq[k], tau[k - 1], dts[k]).copy())
    assert_allclose(np.array(out), reference, rtol=0, atol=1e-10)


def test_reset_mid_run_starts_the_compiled_update_over():
    model = panda()
    dts, q, dq, tau = _samples(model, 60, seed=8)
    observer = ndo_pin.MomentumObserver(model, 45.0)
    observer.compile()
    _run(observer, dts, q, dq, tau, unchecked=True)
    again = _run(observer, dts[30:], q[30:], dq[30:], tau[30:], unchecked=True)
    fresh = _run(ndo_pin.MomentumObserver(model, 45.0), dts[30:], q[30:], dq[30:], tau[30:], False)
    assert_allclose(again, fresh, rtol=0, atol=1e-10)
