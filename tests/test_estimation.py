"""Batch estimation: the same numbers as the update loop, for every observer, in chunks too."""

from __future__ import annotations

import numpy as np
import pytest

import ndo_pin
from ndo_pin.errors import InvalidInputError, LogError
from ndo_pin.estimation import estimate, estimate_chunks
from ndo_pin.logs import JointLog, model_joint_names


@pytest.fixture(scope="module")
def panda7():
    return ndo_pin.load_model("panda_arm")  # the Panda with its fingers locked: nv = 7


def _log(model, n=1200, seed=0):
    """A random walk with 0.8–1.2 ms jitter: equality with the loop needs no physics."""
    rng = np.random.default_rng(seed)
    t = np.cumsum(rng.uniform(0.8e-3, 1.2e-3, n))
    q = np.cumsum(rng.normal(size=(n, model.nv)) * 1e-3, axis=0)
    dq = np.cumsum(rng.normal(size=(n, model.nv)) * 1e-2, axis=0)
    tau = rng.normal(size=(n, model.nv)) * 5.0
    return JointLog.from_arrays(t, q, tau, dq=dq, joint_names=model_joint_names(model))


def _loop(observer, log):
    observer.reset(log.q[0], log.dq[0])
    out = [observer.estimate]
    for k in range(1, len(log)):
        out.append(observer.update(log.q[k], log.dq[k], log.tau[k - 1], log.t[k] - log.t[k - 1]))
    return np.array(out)


OBSERVERS = {
    "ndo-momentum": lambda m: ndo_pin.NonlinearDisturbanceObserver(m, 100.0),
    "ndo-implicit": lambda m: ndo_pin.NonlinearDisturbanceObserver(m, 100.0, method="implicit"),
    "ndo-explicit": lambda m: ndo_pin.NonlinearDisturbanceObserver(m, 0.5, method="explicit"),
    "ndo-matrix-gain": lambda m: ndo_pin.NonlinearDisturbanceObserver(
        m, 30.0 * np.eye(m.nv) + np.tril(np.ones((m.nv, m.nv)))
    ),
    "momentum": lambda m: ndo_pin.MomentumObserver(m, 45.0),
    "momentum-full-gain": lambda m: ndo_pin.MomentumObserver(
        m, 45.0 * np.eye(m.nv) + 0.5 * np.triu(np.ones((m.nv, m.nv)))
    ),
    "dob-2": lambda m: ndo_pin.LinearDisturbanceObserver(m, 45.0),
    "dob-1-decoupled": lambda m: ndo_pin.LinearDisturbanceObserver(
        m, 30.0, order=1, nominal="decoupled"
    ),
}


@pytest.mark.parametrize("name", list(OBSERVERS))
@pytest.mark.parametrize("robot", ["arm3r", "panda7"])
def test_batch_equals_the_update_loop(name, robot, arm3r, panda7):
    model = arm3r if robot == "arm3r" else panda7
    log = _log(model)
    observer = OBSERVERS[name](model)
    expected = _loop(observer, log)
    result = estimate(OBSERVERS[name](model), log, chunk_size=500)
    np.testing.assert_allclose(result.f_hat, expected, rtol=0, atol=1e-12)
    assert result.observer == type(observer).__name__
    np.testing.assert_array_equal(result.t, log.t)


@pytest.mark.parametrize("name", ["ndo-momentum", "momentum", "dob-2", "ndo-explicit"])
def test_chunks_equal_the_whole_log_and_leave_the_loop_state(name, panda7):
    log = _log(panda7, n=900, seed=3)
    whole = estimate(OBSERVERS[name](panda7), log, chunk_size=10_000)
    observer = OBSERVERS[name](panda7)
    small = estimate(observer, log, chunk_size=7)
    np.testing.assert_allclose(small.f_hat, whole.f_hat, rtol=0, atol=1e-12)
    pieces = [log.rows(0, 250), log.rows(250, 251), log.rows(251, 900)]
    streamed = np.vstack([e.f_hat for e in estimate_chunks(OBSERVERS[name](panda7), pieces)])
    np.testing.assert_allclose(streamed, whole.f_hat, rtol=0, atol=1e-12)
    # The observer continues as if it had run the loop: one more sample agrees.
    reference = OBSERVERS[name](panda7)
    _loop(reference, log)
    args = (log.q[-1] + 1e-4, log.dq[-1] + 1e-3, log.tau[-1], 1e-3)
    np.testing.assert_allclose(observer.update(*args), reference.update(*args), atol=1e-12)


def test_settings_are_recorded(arm3r):
    result = estimate(ndo_pin.MomentumObserver(arm3r, 45.0), _log(arm3r, n=20))
    assert result.settings["gain"] == (45.0 * np.eye(3)).tolist()
    assert result.settings["friction"] is None


def test_bad_logs_say_what_is_wrong(arm3r):
    observer = ndo_pin.NonlinearDisturbanceObserver(arm3r, 50.0)
    log = _log(arm3r, n=10)
    with pytest.raises(LogError, match="at least two samples, got 1"):
        estimate(observer, log.rows(0, 1))
    without_velocity = JointLog.from_arrays(log.t, log.q, log.tau, joint_names=log.joint_names)
    with pytest.raises(LogError, match="with_velocity_from_positions"):
        estimate(observer, without_velocity)
    renamed = JointLog.from_arrays(log.t, log.q, log.tau, dq=log.dq)
    with pytest.raises(LogError, match=r"missing \[.*\], extra \['joint_1'"):
        estimate(observer, renamed)
    with pytest.raises(InvalidInputError, match="expected an observer"):
        estimate(object(), log)
    with pytest.raises(LogError, match="start after"):
        list(estimate_chunks(observer, [log, log]))


@pytest.mark.parametrize("name", ["ndo-momentum", "ndo-implicit", "momentum", "dob-2"])
def test_batch_with_friction_equals_the_loop(name, panda7):
    friction = ndo_pin.JointFriction([2.0] * 7, [0.5] * 7, [0.1] * 7, velocity_scale=0.05)
    log = _log(panda7, n=400, seed=5)

    def make():
        observer = OBSERVERS[name](panda7)
        kind, kwargs = type(observer), {"friction": friction}
        if kind is ndo_pin.NonlinearDisturbanceObserver:
            return kind(panda7, observer.gain, method=observer.method, **kwargs)
        if kind is ndo_pin.MomentumObserver:
            return kind(panda7, observer.gain, **kwargs)
        return kind(panda7, observer.bandwidth, observer.order, **kwargs)

    expected = _loop(make(), log)
    result = estimate(make(), log, chunk_size=150)
    np.testing.assert_allclose(result.f_hat, expected, rtol=0, atol=1e-12)
    assert result.settings["friction"] == friction.to_dict()
    plain = estimate(OBSERVERS[name](panda7), log)
    assert np.abs(plain.f_hat - result.f_hat).max() > 0.1  # the friction did enter


def test_bench_batch_agrees_with_the_loop():
    from ndo_pin.bench.batch import bench_batch, format_batch

    rows = bench_batch(1500, observers=("ndo", "dob"))
    assert [r.max_difference < 1e-12 for r in rows] == [True, True]
    assert "ndo " in format_batch(rows) and rows[0].nv == 7
