"""Contacts on the five vendored trials of a real Panda touched by a gloved hand (77 touches,
tests/data/panda_touches, reader tests/_panda_touches.py), on ndo_pin's momentum residual
(K = 45, the nominal fingerless Panda, no friction model). A touch is the glove's span; an
event found it when it starts within (−20 ms, end + 0.2 s) of a touch not found before, else
it is a false alarm (tests/_touches.py ``score``); time after the first second is counted.

The reference is the textbook rule on the residual tared on the first second (its mean taken
off): an event starts when some |r_j| > T and lasts while some |r_j| > h·T (h = 0.7). Raising
T plays the part of weaker touches (the link-2 trial's touches peak at 2.8–3.5 N·m: at T = 3
they are at the threshold). Measured here (the test prints it):

====================================  =======  =======  =======
rule                                  T = 1    T = 2    T = 3
====================================  =======  =======  =======
textbook, tared residual              77 / 0   77 / 2   73 / 0
detect_contacts(threshold=T, h=0.7)   77 / 0   77 / 0   73 / 0
the same, raw residual, quiet=1.0     77 / 0   77 / 0   73 / 0
the same before (smoothing and
tare tracking on with a given T)      77 / 0   65 / 0   61 / 0
====================================  =======  =======  =======

(found / false alarms; the first two rows on the tared residual). On the raw residual, T
given alone is applied untared, as documented, and so is the textbook rule's: 77 / 1 against
the textbook's 77 / 10 at T = 1 (joint 1's static error, 0.4 N·m, plus its noise), 77 / 0
both at T = 2. The default (quiet window, nothing set): 77 / 0, and still 0 false
alarms with thresholds floored at 0.3 N·m instead of 0.4 (2 before events needed three
samples). Franka's own estimate through the textbook rule: 68 / 0 as it comes, 77 / 0 tared.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
from _panda_touches import TRIALS, trial
from _robots import panda
from _touches import Touch, score

import ndo_pin
from ndo_pin.residual import detect_contacts

QUIET = 1.0  # [s]: the default quiet window; every trial's first touch comes after 1.1 s
H = 0.7


def textbook(t: np.ndarray, r: np.ndarray, threshold: float, h: float = H) -> list:
    """Events of the textbook rule on r (N, nv): start where max_j |r_j| > T, last while
    max_j |r_j| > h·T (no filter, no minimum length)."""
    largest = np.abs(r).max(axis=1)
    events, i = [], 0
    while i < len(t):
        if largest[i] > threshold:
            j = i
            while j + 1 < len(t) and largest[j + 1] > h * threshold:
                j += 1
            events.append(SimpleNamespace(start=t[i], end=t[j], joint=0))
            i = j + 1
        else:
            i += 1
    return events


def tared(t: np.ndarray, r: np.ndarray) -> np.ndarray:
    return r - r[t - t[0] <= QUIET].mean(axis=0)


@pytest.fixture(scope="module")
def trials():
    """(touches, estimate, Franka's estimate) per trial."""
    found = []
    for name in TRIALS:
        data = trial(name)
        estimate = ndo_pin.estimate(ndo_pin.MomentumObserver(panda()), data.log)
        touches = [Touch(a, b, data.link, np.nan) for a, b in data.touches]
        found.append((touches, estimate, data.tau_ext))
    return found


def _total(trials, rule) -> tuple[int, int, int, int]:
    """(touches, found, false alarms, isolated beyond the touched link) over the trials."""
    totals = np.zeros(4, int)
    for touches, estimate, tau_ext in trials:
        events = rule(estimate, tau_ext)
        s = score(events, touches, estimate.t[-1] - estimate.t[0], QUIET)
        totals += (s.touches, s.found, s.false_alarms, s.beyond)
    return tuple(int(x) for x in totals)


@pytest.mark.parametrize("threshold", [1.0, 2.0, 3.0])
def test_a_given_threshold_finds_what_the_textbook_rule_finds(trials, threshold):
    def reference(estimate, _):
        return textbook(estimate.t, tared(estimate.t, estimate.f_hat), threshold)

    def ours(estimate, _):
        residual = SimpleNamespace(t=estimate.t, f_hat=tared(estimate.t, estimate.f_hat))
        return detect_contacts(residual, threshold=threshold, hysteresis=H)

    def windowed(estimate, _):  # the raw residual, tared by detect_contacts on the window
        return detect_contacts(estimate, quiet=QUIET, threshold=threshold, hysteresis=H)

    def raw_reference(estimate, _):
        return textbook(estimate.t, estimate.f_hat, threshold)

    def raw(estimate, _):
        return detect_contacts(estimate, threshold=threshold, hysteresis=H)

    _, raw_found, raw_false, _ = _total(trials, raw_reference)
    _, ours_found, ours_false, _ = _total(trials, raw)
    print(f"T = {threshold}, raw residual: textbook {raw_found}/77, {raw_false} false;"
          f" detect_contacts {ours_found}/77, {ours_false} false")  # fmt: skip
    assert ours_found >= raw_found and ours_false <= raw_false
    touches, found, false_alarms, _ = _total(trials, reference)
    assert touches == 77
    for rule in (ours, windowed):
        _, ours_found, ours_false, beyond = _total(trials, rule)
        print(
            f"T = {threshold}: textbook {found}/{touches}, {false_alarms} false;"
            f" {rule.__name__} {ours_found}/{touches}, {ours_false} false, {beyond} beyond"
        )
        assert ours_found >= found and ours_false <= false_alarms
        if threshold == 1.0:  # the setting: every touch, no false alarm (both)
            assert ours_found == 77 and ours_false == 0


def test_the_default_finds_every_touch_without_a_false_alarm(trials):
    touches, found, false_alarms, beyond = _total(trials, lambda e, _: detect_contacts(e))
    print(f"default: {found}/{touches}, {false_alarms} false alarms, {beyond} beyond the link")
    assert found / touches >= 0.99 and false_alarms == 0 and beyond == 0
    # a margin: thresholds floored 25 % lower still raise no false alarm (a single sample
    # above them did, before an event needed three)
    _, found, false_alarms, _ = _total(trials, lambda e, _: detect_contacts(e, floor=0.3))
    assert found == touches and false_alarms == 0


def test_frankas_own_estimate_through_the_textbook_rule(trials):
    """The reference the issue quotes: Franka's estimate has offsets of its own; tared, it
    finds every touch."""
    raw = _total(trials, lambda e, tau: textbook(e.t, tau, 1.0))
    taken = _total(trials, lambda e, tau: textbook(e.t, tared(e.t, tau), 1.0))
    print(f"Franka's estimate, textbook T = 1: {raw[1]}/{raw[0]} as it comes, {taken[1]} tared")
    assert taken[1] == 77 and taken[2] == 0 and raw[1] < taken[1]
