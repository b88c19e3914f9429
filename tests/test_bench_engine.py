"""The engine benchmark: its yardstick, the loop before the engine, gives the same q bit for bit."""

from __future__ import annotations

import numpy as np

from ndo_pin.bench.engine import EngineBench, _Yardstick, bench_engine, format_engine
from ndo_pin.sim.scenarios import FRICTION_PAYLOAD, RIPPLE
from ndo_pin.sim.simulate import nominal_model, simulate


def test_engine_repeats_the_old_loop_bit_for_bit():
    model = nominal_model("arm3r")
    for scenario in (FRICTION_PAYLOAD, RIPPLE):
        old = _Yardstick(scenario, model).run(0.5)
        new = simulate(scenario, compensate=True, duration=0.5, model=model)
        np.testing.assert_array_equal(new.q, old)


def test_bench_engine_times_both_and_formats_a_line():
    row = bench_engine(duration=0.05, repeat=1)
    assert isinstance(row, EngineBench) and row.max_q_difference == 0.0
    assert row.before_s > 0.0 and row.after_s > 0.0
    assert row.speedup == row.before_s / row.after_s
    assert "faster" in format_engine(row) and "0.05 s at 1 kHz" in format_engine(row)
