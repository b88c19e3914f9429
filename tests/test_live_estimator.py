"""The live estimator: offline ``estimate`` on what it recorded gives its estimate, its stamps
are a JointLog's, its recorder wraps as documented, and its steady state does not grow."""

from __future__ import annotations

import gc
import subprocess
import sys
import tracemalloc
import warnings

import numpy as np
import pinocchio as pin
import pytest

import ndo_pin
from ndo_pin.errors import InvalidInputError, NdoWarning
from ndo_pin.live import CausalVelocityFilter, LiveEstimator, LiveResult
from ndo_pin.logs import JointLog, model_joint_names


@pytest.fixture(scope="module")
def panda7():
    return ndo_pin.load_model("panda_arm")


def _samples(n, nv=7, seed=0):
    """A random walk with 0.8–1.2 ms jitter: equality with offline needs no physics."""
    rng = np.random.default_rng(seed)
    t = np.cumsum(rng.uniform(0.8e-3, 1.2e-3, n))
    q = np.cumsum(rng.normal(size=(n, nv)) * 1e-3, axis=0)
    dq = np.cumsum(rng.normal(size=(n, nv)) * 1e-2, axis=0)
    tau = rng.normal(size=(n, nv)) * 5.0
    return t, q, dq, tau


FRICTION = ndo_pin.JointFriction([2.0] * 7, [0.5] * 7, [0.1] * 7, velocity_scale=0.05)
OBSERVERS = {
    "ndo": lambda m: ndo_pin.NonlinearDisturbanceObserver(m, 100.0),
    "ndo-friction": lambda m: ndo_pin.NonlinearDisturbanceObserver(m, 100.0, friction=FRICTION),
    "momentum": lambda m: ndo_pin.MomentumObserver(m, 45.0),
    "momentum-friction": lambda m: ndo_pin.MomentumObserver(m, 45.0, friction=FRICTION),
    "dob": lambda m: ndo_pin.LinearDisturbanceObserver(m, 45.0),
    "dob-friction": lambda m: ndo_pin.LinearDisturbanceObserver(m, 45.0, friction=FRICTION),
}


def _run(est, t, q, dq, tau):
    live = []
    for k in range(len(t)):
        live.append(est.step(t[k], q[k], dq[k], tau[k]).copy())
    return np.array(live)


@pytest.mark.parametrize("name", list(OBSERVERS))
def test_offline_estimate_on_the_live_log_is_the_live_estimate(name, panda7):
    t, q, dq, tau = _samples(300, seed=1)
    est = LiveEstimator(OBSERVERS[name](panda7), capacity=400)
    live = _run(est, t, q, dq, tau)
    res = est.finish()
    assert isinstance(res, LiveResult) and res.dropped == 0 and res.contacts == ()
    np.testing.assert_array_equal(res.log.t, t)
    np.testing.assert_array_equal(res.log.q, q)
    np.testing.assert_array_equal(res.log.dq, dq)
    np.testing.assert_array_equal(res.log.tau, tau)
    np.testing.assert_array_equal(res.estimate.f_hat, live)
    assert res.log.joint_names == model_joint_names(panda7) and res.log.source == "live"
    offline = ndo_pin.estimate(OBSERVERS[name](panda7), res.log)
    np.testing.assert_allclose(offline.f_hat, res.estimate.f_hat, rtol=0, atol=1e-12)
    assert offline.settings == res.estimate.settings and res.estimate.observer == offline.observer
    assert np.abs(live).max() > 1.0  # the observer did estimate something


@pytest.mark.parametrize("kind", [{"cutoff": 150.0}, {"window": 5}])
def test_with_a_velocity_filter_the_log_keeps_what_the_observer_used(kind, panda7):
    t, q, dq, tau = _samples(200, seed=2)
    noisy = dq + np.random.default_rng(3).normal(0.0, 0.05, dq.shape)
    est = LiveEstimator(
        OBSERVERS["momentum"](panda7), capacity=200, velocity_filter=CausalVelocityFilter(**kind)
    )
    _run(est, t, q, noisy, tau)
    res = est.finish()
    np.testing.assert_array_equal(res.dq_measured, noisy)
    assert np.abs(res.log.dq - noisy).max() > 0.01  # the log holds the filtered velocity
    offline = ndo_pin.estimate(OBSERVERS["momentum"](panda7), res.log)
    np.testing.assert_allclose(offline.f_hat, res.estimate.f_hat, rtol=0, atol=1e-12)


def test_integer_nanosecond_stamps_are_read_as_from_stamps_reads_them(panda7):
    _, q, dq, tau = _samples(50, seed=4)
    rng = np.random.default_rng(5)
    stamps = 1_700_000_000_123_456_789 + np.cumsum(rng.integers(800_000, 1_200_000, 50))
    est = LiveEstimator(OBSERVERS["ndo"](panda7), capacity=64)
    for k, ns in enumerate(stamps):  # NumPy integers for half of them, Python ints for the rest
        est.step(int(ns) if k % 2 else ns, q[k], dq[k], tau[k])
    res = est.finish()
    expected = JointLog.from_stamps(stamps, q, tau, dq=dq, joint_names=model_joint_names(panda7))
    np.testing.assert_array_equal(res.log.t, expected.t)  # bit for bit: so is every dt
    assert res.log.start_ns == expected.start_ns == int(stamps[0])
    np.testing.assert_array_equal(res.log.stamps_ns, stamps)
    offline = ndo_pin.estimate(OBSERVERS["ndo"](panda7), expected)
    np.testing.assert_allclose(offline.f_hat, res.estimate.f_hat, rtol=0, atol=1e-12)


def test_a_full_ring_overwrites_the_oldest_rows_and_counts_them(panda7):
    t, q, dq, tau = _samples(250, seed=6)
    est = LiveEstimator(OBSERVERS["momentum"](panda7), capacity=100, timed=True)
    assert est.latest() is None
    live = _run(est, t, q, dq, tau)
    latest_t, latest_q, latest_f = est.latest()  # a viewer's copies of the last sample
    assert latest_t == t[-1]
    np.testing.assert_array_equal(latest_q, q[-1])
    np.testing.assert_array_equal(latest_f, live[-1])
    with pytest.warns(NdoWarning, match=r"capacity of 100 rows: the first 150 were dropped"):
        res = est.finish()
    assert res.dropped == 150 and len(res.log) == 100 and est.count == 250
    np.testing.assert_array_equal(res.log.t, t[150:])
    np.testing.assert_array_equal(res.log.tau, tau[150:])
    np.testing.assert_array_equal(res.estimate.f_hat, live[150:])
    assert res.timing.durations.shape == (100,) and np.all(res.timing.durations > 0)
    assert res.timing.p50 <= res.timing.p99 <= res.timing.max
    assert "over 100 steps" in res.timing.summary()


def test_the_ring_costs_what_docs_live_says(panda7):
    plain = LiveEstimator(OBSERVERS["ndo"](panda7), capacity=60_000).ring
    arrays = (plain.t, plain.q, plain.dq, plain.tau, plain.f_hat)
    row = sum(a.nbytes for a in arrays) / 60_000
    assert row == 8 * (1 + 7 + 3 * 7) == 232 and plain.dq_measured is None
    assert round(row * 60_000 / 1e6) == 14  # "about 14 MB a minute at 1 kHz"
    full = LiveEstimator(
        OBSERVERS["ndo"](panda7),
        capacity=10,
        velocity_filter=CausalVelocityFilter(cutoff=1.0),
        timed=True,
    ).ring
    assert full.dq_measured.nbytes == 8 * 7 * 10 and full.cost_ns.nbytes == 8 * 10


def test_a_refused_sample_leaves_the_estimator_unchanged(panda7):
    t, q, dq, tau = _samples(60, seed=7)
    reference = _run(LiveEstimator(OBSERVERS["ndo"](panda7), capacity=60), t, q, dq, tau)
    est = LiveEstimator(OBSERVERS["ndo"](panda7), capacity=60)
    _run(est, t[:30], q[:30], dq[:30], tau[:30])
    bad = q[30].copy()
    bad[3] = np.nan
    with pytest.raises(InvalidInputError, match=r"expected finite q, got nan at index 3"):
        est.step(t[30], bad, dq[30], tau[30])
    with pytest.raises(InvalidInputError, match=r"expected t after the previous sample's"):
        est.step(t[29], q[30], dq[30], tau[30])
    rest = _run(est, t[30:], q[30:], dq[30:], tau[30:])
    np.testing.assert_array_equal(rest, reference[30:])
    assert est.count == 60


def test_steady_state_steps_do_not_grow_memory(panda7):
    from ndo_pin.residual.detector import ContactDetector

    t, q, dq, tau = _held_panda_with_pushes(panda7)  # no push before 1.4 s
    est = LiveEstimator(
        OBSERVERS["momentum"](panda7),
        capacity=1200,
        velocity_filter=CausalVelocityFilter(window=4),
        detector=ContactDetector(7, quiet=0.15),
        timed=True,
    )
    _run(est, t[:200], q[:200], dq[:200], tau[:200])  # warm-up: caches, first-call paths
    step = est.step
    tracemalloc.start()
    try:
        for k in range(200, 300):  # traced: what a step replaces (the observer's last
            step(t[k], q[k], dq[k], tau[k])  # arrays) is now counted before and after
        before, _ = tracemalloc.get_traced_memory()
        tracemalloc.reset_peak()
        for k in range(300, 1200):
            step(t[k], q[k], dq[k], tau[k])
        after, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert est.finish().contacts == ()  # the detector watched, and saw no push
    # 900 steps: nothing kept (a per-step leak of one float would be 21 kB), and the
    # transient temporaries of one step stay under 16 kB (7.5 kB measured).
    assert abs(after - before) < 256
    assert peak - before < 16384


def test_running_holds_the_garbage_collector_off_and_restores_it(panda7):
    est = LiveEstimator(OBSERVERS["ndo"](panda7), capacity=8)
    assert gc.isenabled()
    with pytest.raises(RuntimeError, match="boom"), est.running():
        assert not gc.isenabled() and gc.get_freeze_count() > 0
        with est.running():  # nested: the outer block still holds it off
            pass
        assert not gc.isenabled()
        raise RuntimeError("boom")
    assert gc.isenabled() and gc.get_freeze_count() == 0
    gc.disable()
    try:
        with est.running():
            pass
        assert not gc.isenabled()  # a collector that was off stays off
    finally:
        gc.enable()


class _FakeDetector:
    """Events where max |f̂| crosses a threshold: enough to test the wiring."""

    def __init__(self, threshold):
        self.threshold, self.active, self.calls, self._events = threshold, None, 0, []

    def update(self, t, f_hat):
        self.calls += 1
        above = float(np.abs(f_hat).max()) > self.threshold
        if above and self.active is None:
            self.active = t
            return 1
        if not above and self.active is not None:
            self._events.append((self.active, t))
            self.active = None
            return 2
        return 0

    def finish(self, t=None):
        if self.active is None:
            return 0
        self._events.append((self.active, t))
        self.active = None
        return 2

    @property
    def events(self):
        return tuple(self._events)


def test_a_detector_sees_every_estimate_and_on_contact_every_event(panda7):
    t, q, dq, tau = _samples(300, seed=9)
    detector, seen = _FakeDetector(threshold=3.0), []
    est = LiveEstimator(
        OBSERVERS["momentum"](panda7),
        capacity=300,
        detector=detector,
        on_contact=lambda code, at: seen.append((code, at)),
    )
    live = _run(est, t, q, dq, tau)
    res = est.finish()
    assert detector.calls == 300
    above = np.abs(live).max(axis=1) > 3.0
    starts = np.flatnonzero(np.diff(above.astype(int)) == 1) + 1
    assert len(starts) >= 2  # the test needs events
    assert [s for s in seen if s[0] == 1] == [(1, t[k]) for k in starts]
    assert res.contacts == detector.events and len(res.contacts) == len(starts)
    assert len([s for s in seen if s[0] == 2]) == len(res.contacts)  # finish's end too
    assert est.finish().contacts == res.contacts  # a second finish does not close twice


def _held_panda_with_pushes(model, seconds=3.0, seed=12):
    """A Panda held still (q, q̇ with sensor noise) whose joint torques read the gravity
    torque plus noise, minus two pushes: the observer sees them as f_dis."""
    rng = np.random.default_rng(seed)
    n = int(seconds * 1000)
    t = np.arange(n) * 1e-3
    pose = np.array([0.0, -0.3, 0.0, -1.9, 0.0, 1.7, 0.8])
    q = pose + rng.normal(0.0, 1e-5, (n, 7))
    dq = rng.normal(0.0, 2e-3, (n, 7))
    gravity = pin.computeGeneralizedGravity(model, model.createData(), pose)
    tau = gravity + rng.normal(0.0, 0.05, (n, 7))
    for start, stop, joint, size in ((1.4, 1.7, 3, 4.0), (2.2, 2.6, 5, 2.5)):
        inside = (t >= start) & (t < stop)
        tau[inside, joint] -= size
        tau[inside, :joint] -= 0.3 * size  # the proximal joints feel it too
    return t, q, dq, tau


def test_live_contacts_are_detect_contacts_on_the_live_estimate(panda7):
    from ndo_pin.residual.detector import ENDED, STARTED, ContactDetector

    t, q, dq, tau = _held_panda_with_pushes(panda7)
    seen = []
    detector = ContactDetector(7, quiet=1.0, joint_names=model_joint_names(panda7))
    est = LiveEstimator(
        OBSERVERS["momentum"](panda7),
        capacity=len(t),
        detector=detector,
        on_contact=lambda code, at: seen.append((code, at)),
    )
    with est.running():
        _run(est, t, q, dq, tau)
    res = est.finish()
    offline = ndo_pin.detect_contacts(res.estimate, quiet=1.0)
    assert len(res.contacts) == len(offline) == 2
    for live, batch in zip(res.contacts, offline, strict=True):
        assert (live.start, live.end, live.joint, live.joint_name) == (
            batch.start,
            batch.end,
            batch.joint,
            batch.joint_name,
        )
        np.testing.assert_array_equal(live.peak, batch.peak)
    assert [c.joint for c in res.contacts] == [3, 5]
    assert [c.start for c in res.contacts] == pytest.approx([1.4, 2.2], abs=0.03)
    assert [code for code, _ in seen] == [STARTED, ENDED, STARTED, ENDED]


def test_bad_inputs_say_what_is_wrong(panda7):
    with pytest.raises(InvalidInputError, match="expected an observer"):
        LiveEstimator(object(), capacity=10)
    observer = OBSERVERS["ndo"](panda7)
    with pytest.raises(InvalidInputError, match="expected capacity as an integer >= 2, got 1"):
        LiveEstimator(observer, capacity=1)
    with pytest.raises(InvalidInputError, match=r"expected a detector with update\(t, f_hat\)"):
        LiveEstimator(observer, capacity=10, detector=object())
    with pytest.raises(InvalidInputError, match="expected velocity_filter as a Causal"):
        LiveEstimator(observer, capacity=10, velocity_filter=0.5)
    with pytest.raises(InvalidInputError, match="expected on_contact as a callable"):
        LiveEstimator(observer, capacity=10, on_contact=3)
    wheel = pin.Model()
    joint = wheel.addJoint(0, pin.JointModelRUBZ(), pin.SE3.Identity(), "wheel")
    wheel.appendBodyToJoint(joint, pin.Inertia.Random(), pin.SE3.Identity())
    with pytest.raises(InvalidInputError, match=r"nq = nv, got nq = 2, nv = 1"):
        LiveEstimator(ndo_pin.MomentumObserver(wheel), capacity=10)
    est = LiveEstimator(observer, capacity=10)
    with pytest.raises(InvalidInputError, match="at least one sample before finish"):
        est.finish()
    zeros = np.zeros(7)
    with pytest.raises(InvalidInputError, match=r"expected q of shape \(7,\), got shape \(6,\)"):
        est.step(0.0, np.zeros(6), zeros, zeros)
    with pytest.raises(InvalidInputError, match=r"expected tau of shape \(7,\), got shape \(\)"):
        est.step(0.0, zeros, zeros, 1.0)  # a scalar would broadcast into the row
    with pytest.raises(InvalidInputError, match="expected dq as 7 numbers"):
        est.step(0.0, zeros, ["a"] * 7, zeros)
    with pytest.raises(InvalidInputError, match="expected t as float seconds or integer"):
        est.step("0.0", zeros, zeros, zeros)
    est.step(0.0, list(zeros), zeros, zeros)
    with pytest.raises(InvalidInputError, match="expected t in float seconds as the first"):
        est.step(1_000_000, zeros, zeros, zeros)
    with pytest.raises(InvalidInputError, match=r"after the previous sample's 0.0 s, got nan s"):
        est.step(float("nan"), zeros, zeros, zeros)
    est.finish()
    with pytest.raises(InvalidInputError, match="expected step\\(\\) before finish"):
        est.step(1.0, zeros, zeros, zeros)


def test_the_velocity_filter_refuses_what_it_cannot_do(panda7):
    with pytest.raises(InvalidInputError, match="expected exactly one of cutoff="):
        CausalVelocityFilter()
    with pytest.raises(InvalidInputError, match="expected exactly one of cutoff="):
        CausalVelocityFilter(cutoff=1.0, window=3)
    with pytest.raises(InvalidInputError, match=r"expected cutoff > 0 \[rad/s\], got -1.0"):
        CausalVelocityFilter(cutoff=-1.0)
    with pytest.raises(InvalidInputError, match="expected window as an integer >= 2, got 1"):
        CausalVelocityFilter(window=1)
    with pytest.raises(InvalidInputError, match=r"expected nq = nv for the slope of q"):
        CausalVelocityFilter(window=3).reset(2, 1)
    with pytest.raises(InvalidInputError, match=r"expected dt > 0 \[s\], got 0.0"):
        CausalVelocityFilter(window=3).delay(0.0)


def _filtered(filt, t, q, dq):
    filt.reset(q.shape[1], dq.shape[1])
    out = np.empty_like(dq)
    for k in range(len(t)):
        filt.update(t[k], q[k], dq[k], out[k])
    return out


@pytest.mark.parametrize("cutoff", [20.0, 100.0, 400.0])
def test_the_low_pass_delays_a_velocity_ramp_by_its_stated_delay(cutoff):
    dt, a = 1e-3, 2.0
    t = np.arange(4000) * dt
    v = _filtered(CausalVelocityFilter(cutoff=cutoff), t, np.zeros((4000, 1)), a * t[:, None])
    delay = CausalVelocityFilter(cutoff=cutoff).delay(dt)
    # Settled (40 time constants at the lowest corner): v_k = a (t_k − delay) exactly.
    np.testing.assert_allclose(v[-1000:, 0], a * (t[-1000:] - delay), rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(delay, 1.0 / cutoff - dt / 2, rtol=0.05 * cutoff * dt + 1e-3)


def test_the_delays_docs_live_quotes():
    assert round(CausalVelocityFilter(cutoff=200.0).delay(1e-3) * 1e3, 1) == 4.5  # ms
    assert CausalVelocityFilter(window=5).delay(1e-3) == pytest.approx(2e-3)


@pytest.mark.parametrize("window", [2, 5, 12])
def test_the_slope_is_exact_at_constant_velocity_and_late_by_half_its_window(window):
    dt, rng = 1e-3, np.random.default_rng(10)
    t = 5.0 + np.arange(100) * dt
    filt = CausalVelocityFilter(window=window)
    line = _filtered(filt, t, (0.3 + 1.5 * (t - 5.0))[:, None], np.zeros((100, 1)))
    np.testing.assert_allclose(line[1:, 0], 1.5, rtol=1e-9)  # warm-up included
    a = 3.0
    v = _filtered(filt, t, (0.5 * a * (t - 5.0) ** 2)[:, None], np.zeros((100, 1)))
    expected = a * (t - 5.0 - filt.delay(dt))
    np.testing.assert_allclose(v[window:, 0], expected[window:], rtol=1e-9, atol=1e-10)
    assert filt.delay(dt) == pytest.approx((window - 1) / 2 * dt)
    # jittered stamps: still exact for a straight line, delay t_k − t̄ for a parabola
    stamps = np.cumsum(rng.uniform(0.7e-3, 1.3e-3, 100))
    v = _filtered(filt, stamps, (0.5 * a * stamps**2)[:, None], np.zeros((100, 1)))
    k = 60
    window_t = stamps[k - window + 1 : k + 1]
    d = window_t - window_t.mean()
    slope = a * (window_t.mean() + 0.5 * (d**3).sum() / (d**2).sum())
    np.testing.assert_allclose(v[k, 0], slope, rtol=1e-8)


def test_live_is_a_namespace_of_the_facade_without_franky():
    code = (
        "import sys, ndo_pin; print(ndo_pin.live.LiveEstimator.__name__,"
        " 'franky' in sys.modules, 'ndo_pin.live.franka' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["LiveEstimator", "False", "False"]
    assert "live" in ndo_pin.__all__


def test_a_ring_filled_exactly_drops_nothing_and_does_not_warn(panda7):
    t, q, dq, tau = _samples(20, seed=11)
    est = LiveEstimator(OBSERVERS["dob"](panda7), capacity=20)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        _run(est, t, q, dq, tau)
        res = est.finish()
    assert res.dropped == 0
    np.testing.assert_array_equal(res.log.t, t)


def test_missed_counts_the_robot_cycles_no_row_holds(panda7):
    """Rows on the robot's 1 ms clock with cycles 5-7 and 20 missing (callbacks dropped):
    four missed; the jittered clock of a whole run (0.8-1.2 ms steps) misses none."""
    ms = np.delete(np.arange(40), [5, 6, 7, 20])
    _, q, dq, tau = _samples(len(ms), seed=4)
    est = LiveEstimator(ndo_pin.MomentumObserver(panda7, 45.0), capacity=100)
    _run(est, ms * 1e-3, q, dq, tau)
    assert est.finish().missed == 4
    t, q, dq, tau = _samples(300, seed=1)
    est = LiveEstimator(ndo_pin.MomentumObserver(panda7, 45.0), capacity=400)
    _run(est, t, q, dq, tau)
    assert est.finish().missed == 0
