"""The shared timing harness: warm-up plus interleaved batches, best batch, bad input."""

from __future__ import annotations

import time

import numpy as np
import pytest

from ndo_pin import timing
from ndo_pin.errors import InvalidInputError
from ndo_pin.models.loading import load_model


def test_sample_is_seeded_and_valid():
    model = load_model("panda")
    q, dq, tau = timing.sample(model, seed=3)
    again = timing.sample(model, seed=3)
    for a, b in zip((q, dq, tau), again, strict=True):
        np.testing.assert_array_equal(a, b)
    assert q.shape == (model.nq,) and dq.shape == tau.shape == (model.nv,)
    assert np.all(np.isfinite(q)) and not np.array_equal(q, timing.sample(model, seed=4)[0])


def test_best_us_runs_one_warm_up_then_interleaved_batches():
    calls = []
    timers = {
        "a": timing.timer("log.append('a')", log=calls),
        "b": timing.timer("log.append('b')", log=calls),
    }
    result = timing.best_us(timers, number=2, repeat=3)
    assert set(result) == {"a", "b"} and all(0.0 < us < 1e3 for us in result.values())
    # Warm-up a, b; then the batches alternate a, b, a, b, ...
    assert "".join(calls) == "aabb" + "aabb" * 3


@pytest.mark.parametrize(("number", "repeat"), [(0, 3), (5, 0)])
def test_best_us_rejects_empty_batches(number, repeat):
    with pytest.raises(InvalidInputError, match=rf"expected number, repeat >= 1, got {number}"):
        timing.best_us({"x": timing.timer("pass")}, number, repeat)


def test_wall_returns_the_result_and_a_time_no_shorter_than_the_call():
    seconds, value = timing.wall(lambda: (time.sleep(0.02), 7)[1])
    assert value == 7
    assert 0.02 <= seconds < 5.0
