"""The family's comparison on data: the real Panda touches (tests/data/panda_touches) and the
simulated messy recorder's moving Panda; the numbers docs/observers.md quotes."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from _panda_touches import TRIALS, trial

from ndo_pin.comparison.arms import panda_arm
from ndo_pin.comparison.recorded import moving_arm_errors
from ndo_pin.comparison.study import observers_for
from ndo_pin.comparison.touches import KS, read_touch_trial, touch_comparison

DATA = Path(__file__).resolve().parent / "data" / "panda_touches"


@pytest.fixture(scope="module")
def panda():
    return panda_arm()


def test_the_library_reader_reads_what_the_test_reader_reads():
    for name in TRIALS:
        mine, theirs = read_touch_trial(DATA / f"{name}.csv.gz"), trial(name)
        np.testing.assert_array_equal(mine.log.t, theirs.log.t)
        np.testing.assert_array_equal(mine.log.q, theirs.log.q)
        np.testing.assert_array_equal(mine.log.tau, theirs.log.tau)
        np.testing.assert_array_equal(mine.touches, theirs.touches)


def test_touches_found_and_delays_at_zero_false_alarms(panda):
    trials = [read_touch_trial(DATA / f"{name}.csv.gz") for name in TRIALS]
    scores = touch_comparison(observers_for(panda.name), trials, panda.model)
    assert KS[0] == 6.0  # the detector's own k first
    for label in ("momentum K=45", "DOB Q² ω=45", "Kalman r=10", "FDO ω=45"):
        score = scores[label]
        assert (score.found, score.total, score.k, score.false_alarms) == (77, 77, 6.0, 0), label
        assert score.delay_max <= 0.075, label  # 0.065 (0.075 for DOB Q²) measured
    smo = scores["SMO ω=45"]
    assert (smo.found, smo.k, smo.false_alarms) == (76, 8.49, 0)
    assert scores["NDO c·X"].found == 69
    np.testing.assert_allclose(scores["momentum K=45"].delay_median, 0.035, atol=1e-3)
    np.testing.assert_allclose(scores["Kalman r=10"].delay_median, 0.040, atol=1e-3)
    quiet = {label: np.linalg.norm(s.quiet_rms) for label, s in scores.items()}
    np.testing.assert_allclose(quiet["momentum K=45"], 0.178, atol=1e-3)
    np.testing.assert_allclose(quiet["SMO ω=45"], 0.807, atol=1e-3)
    np.testing.assert_allclose(quiet["FDO ω=45"], quiet["momentum K=45"], rtol=0.02)


def test_the_sliding_mode_observers_linear_part_alone_is_quiet_at_100_hz(panda):
    import ndo_pin

    trials = [read_touch_trial(DATA / f"{name}.csv.gz") for name in TRIALS]
    linear = {"SMO L=0": lambda model: ndo_pin.SlidingModeObserver(model, rate=0.0)}
    score = touch_comparison(linear, trials, panda.model)["SMO L=0"]
    assert (score.found, score.k, score.false_alarms) == (77, 7.14, 0)
    np.testing.assert_allclose(np.linalg.norm(score.quiet_rms), 0.207, atol=1e-3)  # 0.807 at L = 10
    np.testing.assert_allclose(score.delay_median, 0.045, atol=1e-3)


def test_moving_panda_from_the_messy_recorder(panda):
    errors = {
        k: np.linalg.norm(v) for k, v in moving_arm_errors(panda, observers_for(panda.name)).items()
    }
    expected = {"NDO c·X": 0.623, "momentum K=45": 0.372, "DOB Q² ω=45": 0.233,
                "SMO ω=45": 0.212, "Kalman r=10": 0.145, "FDO ω=45": 0.372}  # fmt: skip
    for label, value in expected.items():
        np.testing.assert_allclose(errors[label], value, atol=1.5e-3, err_msg=label)
