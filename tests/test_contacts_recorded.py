"""Contacts on recorded logs of a Panda held still and touched by hand (tests/_touches.py),
with the README's recipe and its defaults: a momentum observer (K = 45) on the nominal URDF,
``detect_contacts(estimate, quiet=(0.5, 2.5))``.

Seeds: the detector's settings (floors, hysteresis, settle, release, hold, track,
min_duration, significance) were tuned on the 40 s logs of seeds 0–3, then changed once more
after a look at seeds 101–104 (a development set: stick-slip blips on the wrist, events at a
touch's release, a small touch isolated beyond its link). The logs here, seeds 201–204, were
run once with those settings and never tuned on. Each is 30 s (about 8 touches), 2 min of
simulated time in all, recorded once for the module; the simulation is the slow part (this
module waits on it for half a minute or more).

With those settings 32 of 33 held-out touches were found (96.97 %): the one missed, on
seed 204, 1.17 N·m on link 7 one second after the quiet window, moved joint 2's residual by
0.55 N·m at once (its joint slips inside the stiction band, whose friction takes the rest)
and by 1.0 N·m only over the next 0.4 s, which the idle tare's tracking (0.25 s) followed;
joint 2's threshold, 0.69 N·m, was 6σ of the per-sample white noise a momentum observer
passes from the velocity (K·M·q̇ noise, σ 0.115 N·m; about its trend line 0.113: the
window's settling trend was not what set it). The detector now filters f̂ over one sample
and takes the window's spread about its trend line (ndo_pin.residual.detector and
.thresholds): chosen on 30 s logs of seeds 1–20 (160 touches: 156 found with the settings
before, 1 false alarm; 159 found after, none, none beyond, delay median 12 ms, at most
68 ms; two samples' filter found 160 but was 118 ms late on one touch), then run once here.

Measured on seeds 201–204 (test_touches_found_with_the_recipes_defaults prints it): all 33
touches found, no false alarm, no isolation beyond the touched link, onset delay median 10 ms,
at most 64 ms; on fresh seeds 205–208, run once: 31 of 31, none, none beyond. All the tuning
above was on logs held by computed torque, the recorder's hold until issue 17's last round,
which it left for a joint impedance hold (tests/_touches.py). On those logs: 33 of 33 (13 ms
median), and on 205–208 one touch isolated beyond its link (docs/identification.md §6).
The code before issue 17 (RMS thresholds about zero, hysteresis about zero, no re-taring) on
the computed-torque logs: 22 of 33 found (66.7 %), 1.1 false alarms a minute, 6 isolated
beyond their link, delay median 26 ms.
"""

from __future__ import annotations

import numpy as np
import pytest
from _robots import panda
from _touches import score, touch_log

import ndo_pin
from ndo_pin.residual import ContactDetector, detect_contacts

HELD_OUT = (201, 202, 203, 204)  # tuning: seeds 0-3 and 1-20 (30 s); development: 101-104
QUIET = (0.5, 2.5)  # [s]: the hold has settled, the first touch comes after 3 s


@pytest.fixture(scope="module")
def held_out():
    """(log, touches, duration, estimate) per held-out seed."""
    found = []
    for seed in HELD_OUT:
        recorded = touch_log(seed, 30.0)
        observer = ndo_pin.MomentumObserver(panda())  # defaults: K = 45, no friction
        found.append((recorded, ndo_pin.estimate(observer, recorded.log)))
    return found


def test_the_logs_are_as_messy_as_the_real_panda(held_out):
    recorded, estimate = held_out[0]
    log = recorded.log
    rows = len(log.t) / (recorded.duration * 200.0)
    assert 0.40 < rows < 0.50  # 55 % of the 200 Hz messages repeated, dropped by cleaning
    quiet = estimate.f_hat[(estimate.t >= QUIET[0]) & (estimate.t <= QUIET[1])]
    assert np.abs(quiet.mean(axis=0)).max() > 2.0  # a static model error of a few N·m
    # friction at standstill leaves offsets after a touch: 0.3 s after one ends, the residual
    # is more than 0.4 N·m off its pre-touch level on some joint, for most touches
    left = []
    for touch in recorded.touches:
        before = estimate.f_hat[np.searchsorted(estimate.t, touch.start - 0.05)]
        after = estimate.f_hat[np.searchsorted(estimate.t, touch.end + 0.3)]
        left.append(np.abs(after - before).max())
    assert np.median(left) > 0.4 and max(left) < 2.0


def test_touches_found_with_the_recipes_defaults(held_out):
    totals = np.zeros(4, int)
    minutes, delays = 0.0, []
    for recorded, estimate in held_out:
        events = detect_contacts(estimate, quiet=QUIET)
        found = score(events, recorded.touches, recorded.duration, QUIET[1])
        totals += (found.touches, found.found, found.false_alarms, found.beyond)
        minutes += found.minutes
        delays += found.delays
    touches, hits, false_alarms, beyond = totals
    print(
        f"held out: {hits}/{touches} touches found ({100 * hits / touches:.1f} %),"
        f" {false_alarms / minutes:.2f} false alarms a minute, {beyond} beyond the link,"
        f" onset delay median {1e3 * np.median(delays):.0f} ms, max {1e3 * max(delays):.0f} ms"
    )
    assert hits / touches >= 0.97  # issue 17's target; 33/33 measured (32/33 before the filter)
    assert false_alarms / minutes <= 1.0  # 0 measured
    assert beyond == 0
    assert np.median(delays) <= 0.020 and max(delays) <= 0.080  # 10 and 64 ms measured


def test_streamed_events_are_the_offline_ones_on_a_recorded_log(held_out):
    _, estimate = held_out[1]
    detector = ContactDetector(estimate.f_hat.shape[1], quiet=QUIET)
    for t, row in zip(estimate.t.tolist(), estimate.f_hat, strict=True):
        detector.update(t, row)
    detector.finish()
    offline = detect_contacts(estimate, quiet=QUIET)
    assert len(offline) == len(detector.events) > 5
    for a, b in zip(offline, detector.events, strict=True):
        assert (a.start, a.end, a.joint) == (b.start, b.end, b.joint)
        np.testing.assert_array_equal(a.peak, b.peak)
