"""The streaming ``ContactDetector``: codes, callbacks, re-taring, no allocation, and that
``detect_contacts`` gives exactly its events (synthetic residuals; recorded logs of a held
Panda are in test_contacts_recorded.py)."""

from __future__ import annotations

import tracemalloc
from types import SimpleNamespace

import numpy as np
import pytest

import ndo_pin
from ndo_pin.residual import ENDED, NOTHING, STARTED, ContactDetector, detect_contacts
from ndo_pin.residual.detector_step import quiet_step
from ndo_pin.residual.thresholds import SMOOTH

DT = 5e-3  # [s]: 200 Hz


def _residual(seed: int, duration: float = 20.0, nv: int = 7):
    """A held arm's residual: static error, noise, touches that leave offsets, a drift."""
    rng = np.random.default_rng(seed)
    t = np.arange(int(duration / DT)) * DT
    f = rng.normal(0.0, 0.02, (len(t), nv)) + rng.uniform(-4.0, 4.0, nv)
    f += np.outer(t, rng.uniform(-0.005, 0.005, nv))  # 5 mN·m/s drift
    touches = []
    start = 2.0 + rng.uniform(0.0, 1.0)
    while start < duration - 2.0:
        link, length = int(rng.integers(1, nv + 1)), rng.uniform(0.3, 0.7)
        size = rng.uniform(1.0, 17.0) * rng.choice([-1.0, 1.0]) * rng.uniform(0.3, 1.0, link)
        size[np.argmax(np.abs(size))] = np.sign(size[0]) * abs(size).max()
        inside = (t >= start) & (t < start + length)
        f[inside, :link] += size
        after = t >= start + length
        # stiction holds at most what the touch overcame: up to 0.8 N·m, < half the touch
        f[after, :link] += rng.uniform(-1.0, 1.0, link) * np.minimum(0.8, 0.45 * np.abs(size))
        touches.append((start, link))
        start += length + rng.uniform(1.5, 3.0)
    return SimpleNamespace(t=t, f_hat=f), touches


def _stream(estimate, **settings):
    codes, started, ended = [], [], []
    detector = ContactDetector(
        estimate.f_hat.shape[1],
        on_start=lambda s, j: started.append((s, j)),
        on_end=ended.append,
        **settings,
    )
    for t, row in zip(estimate.t.tolist(), estimate.f_hat, strict=True):
        codes.append(detector.update(t, row))
    codes.append(detector.finish(estimate.t[-1]))
    return detector, np.array(codes), started, ended


def _same(a, b):
    assert len(a) == len(b)
    for x, y in zip(a, b, strict=True):
        assert (x.start, x.end, x.peak_time, x.joint, x.onset, x.retared) == (
            y.start, y.end, y.peak_time, y.joint, y.onset, y.retared,
        )  # fmt: skip
        np.testing.assert_array_equal(x.peak, y.peak)
        np.testing.assert_array_equal(x.tare, y.tare)


@pytest.mark.parametrize("seed", range(6))
def test_offline_events_are_the_streamed_ones(seed):
    estimate, touches = _residual(seed)
    detector, codes, started, ended = _stream(estimate)
    offline = detect_contacts(estimate)
    _same(offline, detector.events)
    _same(ended, detector.events)
    # one STARTED and one ENDED per event, callbacks alike
    assert np.count_nonzero(codes == STARTED) == np.count_nonzero(codes == ENDED) == len(ended)
    assert [s for s, _ in started] == [e.start for e in ended]
    # every touch found once, never isolated beyond its link, no false alarm
    assert len(offline) == len(touches)
    for (start, link), event in zip(touches, offline, strict=True):
        assert start <= event.start <= start + 2 * DT and event.joint + 1 <= link
        assert event.onset < event.start


def test_offsets_after_a_touch_are_re_tared_not_merged():
    t = np.arange(4000) * DT
    f = np.tile([3.0, -2.0], (4000, 1))
    f[400:500] += [5.0, 0.0]  # 0.5 s touch on joint 1
    f[500:] += [0.7, 0.0]  # stiction leaves 0.7 N·m
    f[1000:1100] += [0.0, 4.0]
    estimate = SimpleNamespace(t=t, f_hat=f)
    first, second = detect_contacts(estimate)
    assert (first.start, first.joint, first.retared) == (2.0, 0, True)
    np.testing.assert_allclose(first.peak, [5.0, 0.0], atol=1e-12)
    # the one-sample filter comes within T of the new level 2.4 samples after the release
    # (4.3 e^(-u) = 0.4), and the level starts at the last anchor move before that
    assert 2.5 + DT <= first.end <= 2.5 + 3 * DT
    unsmoothed = detect_contacts(estimate, smooth=None)[0]
    assert unsmoothed.end == pytest.approx(2.5, abs=2 * DT)
    assert (second.start, second.joint, second.retared) == (5.0, 1, False)
    # re-tared on the filter's tail, then tracked for 2.4 s: 1e-6 N·m left
    np.testing.assert_allclose(second.tare, [3.7, -2.0], atol=1e-5)
    # the old rule (h·T about the first tare, no re-taring) merges them into one event
    merged = detect_contacts(estimate, settle=1e3, track=None)
    assert len(merged) == 1 and merged[0].end == t[-1]


def test_thresholds_from_the_window_spread_with_floors():
    rng = np.random.default_rng(1)
    t = np.arange(400) * DT
    f = rng.normal([0.0, 0.0, 8.0], [0.001, 0.1, 0.001], (400, 3))
    f[:, 1] += 0.2 * t  # an arm still settling: 0.2 N·m/s, not noise
    detector, _, _, _ = _stream(SimpleNamespace(t=t, f_hat=f), quiet=1.0, smooth=None)
    inside = t <= 1.0
    window = f[inside]
    about_line = window[:, 1] - np.polyval(np.polyfit(t[inside], window[:, 1], 1), t[inside])
    np.testing.assert_allclose(detector.thresholds[1], 6 * about_line.std(), rtol=1e-9)
    assert 6 * window[:, 1].std() > 1.05 * detector.thresholds[1]  # about the mean: inflated
    np.testing.assert_allclose(detector.thresholds[[0, 2]], [0.4, 0.8], rtol=0.01)
    assert detector.tare[2] == pytest.approx(8.0, abs=0.01)  # tracked since, still ~8
    floor = ndo_pin.residual.contact_thresholds(SimpleNamespace(t=t, f_hat=f), threshold=1.0)
    np.testing.assert_allclose(floor, [1.0, 1.0, 1.0])


def test_the_filter_shrinks_white_noise_as_a_first_order_filter_does():
    rng = np.random.default_rng(3)
    t = np.arange(4000) * DT
    f = rng.normal(0.0, 1.0, (4000, 2))
    estimate = SimpleNamespace(t=t, f_hat=f)
    raw = ndo_pin.residual.contact_thresholds(estimate, quiet=19.0, smooth=None)
    smoothed = ndo_pin.residual.contact_thresholds(estimate, quiet=19.0)
    # x_k = (1 − a) x_(k−1) + a f_k with a = 1 − exp(−1/smooth): var x = a / (2 − a) · var f
    a = 1.0 - np.exp(-1.0 / SMOOTH)
    np.testing.assert_allclose(smoothed / raw, np.sqrt(a / (2.0 - a)), rtol=0.1)


def test_steady_state_allocates_nothing():
    rng = np.random.default_rng(2)
    f = rng.normal(0.0, 0.02, (30000, 7))
    f[20000:20100] += 3.0
    t = (np.arange(30000) * 1e-3).tolist()
    rows = list(f)
    detector = ContactDetector(7, quiet=0.5)
    for i in range(2000):
        detector.update(t[i], rows[i])
    tracemalloc.start()
    before = tracemalloc.take_snapshot()
    for i in range(2000, 30000):
        detector.update(t[i], rows[i])
    after = tracemalloc.take_snapshot()
    tracemalloc.stop()
    grown = sum(s.size_diff for s in after.compare_to(before, "filename"))
    assert len(detector.events) == 1
    assert grown < 3000  # [bytes]: the one Contact and the events list, nothing per sample


def test_codes_and_finish():
    t = np.arange(400) * DT
    f = np.zeros((400, 2))
    f[300:] = 3.0
    detector = ContactDetector(2, threshold=1.0, min_duration=0.01, smooth=None)
    codes = [detector.update(time, row) for time, row in zip(t.tolist(), f, strict=True)]
    assert codes.index(STARTED) == 302 and set(codes) == {NOTHING, STARTED}
    # filtered (one sample), the step of 3 crosses 1 at once: 3·(1 − e⁻¹) = 1.9 > 1; a step of
    # 1.2 one sample later (1.2·(1 − e⁻²) = 1.04)
    step = SimpleNamespace(t=t, f_hat=f)
    assert detect_contacts(step, threshold=1.0, smooth=SMOOTH)[0].start == t[300]
    low = SimpleNamespace(t=t, f_hat=f * 0.4)
    assert detect_contacts(low, threshold=1.0, smooth=SMOOTH)[0].start == t[301]
    # a threshold given alone is the textbook rule: no filter unless asked, the step of 1.2
    # crosses at once
    assert detect_contacts(low, threshold=1.0)[0].start == t[300]
    assert detector.active and detector.events == ()
    assert detector.finish(t[-1]) == ENDED and not detector.active
    (event,) = detector.events
    assert (event.start, event.end, event.joint_name) == (1.5, t[-1], "joint_2")
    # a joint counts for isolation above twice its threshold: at 2 T, only the weakest claim
    weak = detect_contacts(SimpleNamespace(t=t, f_hat=f * 2 / 3), threshold=1.0)
    assert weak[0].joint_name == "joint_1" and not any(weak[0].significant)
    assert detector.finish() == NOTHING


@pytest.mark.parametrize("smooth", [SMOOTH, None])
def test_the_compiled_quiet_step_is_its_python_version(smooth):
    """The same events, to the bit, with the quiet step run as plain Python (its source)."""
    estimate, _ = _residual(7)
    events = []
    for compiled in (True, False):
        detector = ContactDetector(7, quiet=(0.5, 2.5), smooth=smooth)
        if not compiled:
            detector._quiet_step = quiet_step
        rows = zip(estimate.t, estimate.f_hat, strict=True)
        codes = [detector.update(float(t), f.copy()) for t, f in rows]
        detector.finish()
        events.append((codes, detector.events, detector.tare))
    assert events[0][0] == events[1][0] and len(events[0][1]) >= 2
    _same(events[0][1], events[1][1])
    np.testing.assert_array_equal(events[0][2], events[1][2])


def test_other_real_dtypes_and_strides_are_taken_as_float64():
    estimate, _ = _residual(3, duration=8.0)
    expected = detect_contacts(estimate)
    detector = ContactDetector(7)
    wide = np.repeat(estimate.f_hat, 2, axis=1)  # a strided view per row below
    for t, f in zip(estimate.t, wide, strict=True):
        detector.update(float(t), f[::2])
    detector.finish()
    _same(expected, detector.events)
    with pytest.raises(ndo_pin.InvalidInputError, match="f_hat as a real array, got dtype complex"):
        ContactDetector(2, threshold=1.0).update(0.0, np.zeros(2, complex))


def test_detector_refuses_bad_input():
    with pytest.raises(ndo_pin.InvalidInputError, match=r"expected nv"):
        ContactDetector(0)
    with pytest.raises(ndo_pin.InvalidInputError, match=r"quiet\[0\] \[s\] as a real number"):
        ContactDetector(2, quiet=("a", "b"))
    with pytest.raises(ndo_pin.InvalidInputError, match="joint_names as 2 names"):
        ContactDetector(2, joint_names=("a",))
    with pytest.raises(ndo_pin.InvalidInputError, match=r"threshold as numbers \(real"):
        ContactDetector(2, threshold=1j)
    with pytest.raises(ndo_pin.InvalidInputError, match=r"threshold as a positive finite"):
        ContactDetector(2, threshold=[1.0, 2.0, 3.0])
    detector = ContactDetector(2, quiet_samples=10)
    with pytest.raises(ndo_pin.InvalidInputError, match=r"shape \(2,\), got list"):
        detector.update(0.0, [0.0, 0.0])
    detector.update(0.0, np.zeros(2))
    with pytest.raises(ndo_pin.InvalidInputError, match="increasing t"):
        detector.update(0.0, np.zeros(2))
    with pytest.raises(ndo_pin.InvalidInputError, match="finite f_hat at t = 0.1"):
        detector.update(0.1, np.array([np.nan, 0.0]))


def _bump(nv: int = 2):
    t = np.arange(3000) * 1e-3
    f = np.zeros((3000, nv))
    f[2000:2100, 0] = 100.0
    return t, f


@pytest.mark.parametrize(
    ("change", "settings", "message"),
    [
        (
            "nan",
            {"quiet": (0.0, 1.0)},
            r"finite f_hat, got nan at sample 500 \(t = 0.5 s\), joint 1",
        ),
        ("reversed", {"threshold": 1.0}, r"increasing t \[s\] in the estimate, got t\[1\]"),
        (None, {"threshold": [1.0, 1.0, 1.0]}, r"threshold as a positive finite .* \(2,\)"),
        (None, {"threshold": 1 + 1j}, r"threshold as numbers \(real"),
        (None, {"threshold": "x"}, r"threshold as numbers \(real"),
        (None, {"quiet": ("a", "b")}, r"quiet\[0\] \[s\] as a real number, got 'a'"),
        (None, {"min_duration": "a"}, r"min_duration \[s\] as a real number, got 'a'"),
        (None, {"joint_names": ("a",)}, r"joint_names as 2 names, got \('a',\)"),
        (None, {"quiet": (5.0, 6.0)}, r"at least 10 samples in the quiet window \(5.0, 6.0\)"),
    ],
)
def test_detect_contacts_names_what_is_wrong(change, settings, message):
    """Issue 18: each of these was a NumPy error, an IndexError or a silent [] before."""
    t, f = _bump()
    if change == "nan":
        f[500, 0] = np.nan  # before: a NaN threshold, and the 100 N·m bump missed
    elif change == "reversed":
        t = t[::-1].copy()  # before: []
    with pytest.raises(ndo_pin.InvalidInputError, match=message):
        detect_contacts(SimpleNamespace(t=t, f_hat=f), **settings)


def test_detect_contacts_takes_a_model_by_name():
    """Issue 18: ``model='arm3r'`` was an AttributeError; now it loads, like elsewhere."""
    model = ndo_pin.load_model("arm3r")
    t, f = _bump(model.nv)
    q = np.zeros((len(t), model.nv))
    log = ndo_pin.JointLog(t, q, q, f, tuple(model.names[1:]))
    (event,) = detect_contacts(SimpleNamespace(t=t, f_hat=f), model="arm3r", log=log, frame="tip")
    assert event.joint_name == model.names[1] and event.wrench is not None
    with pytest.raises(ndo_pin.InvalidInputError, match="expected log as a JointLog, got dict"):
        detect_contacts(SimpleNamespace(t=t, f_hat=f), model="arm3r", log={}, frame="tip")
