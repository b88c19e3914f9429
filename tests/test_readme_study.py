"""The study numbers of docs/studies.md come from the committed 200-sample tables, and those tables
from today's code: each sample is seeded by its index, so any row can be recomputed alone.

``docs/data/study_<robot>.parquet`` are the tables of ``python -m ndo_pin study --samples
200 [--robot panda]`` (the page's runs); recomputing all 200 samples takes ten minutes, a
few of them a few seconds.

Most columns are reproducible to the last bits: the estimation columns come from a run the
observers only watch. A compensated run's tracking is not always: on some samples the closed
loop amplifies a last-bit difference (a Panda joint chattering through its steep tanh friction
near zero velocity): the gap between two runs whose gains differ by 1e-15 grows ~100× every
5 ms and settles at ~1e-4 rad. On Panda sample 0 gains 1e-15 to 1e-14 apart give a momentum
observer's ``tracking_rmse_with`` from 0.17877 to 0.18052 (NDO: 3e-14 apart), and pin 4.1 /
NumPy 2.4 / SciPy 1.17 move it from 0.17912 to 0.17909. Such a column is compared with the
spread those gain perturbations make, measured on the sample itself, not with a fixed number.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest
from _pages import page
from numpy.testing import assert_allclose

from ndo_pin.sim.metrics import run_metrics
from ndo_pin.sim.simulate import scenario_model, simulate
from ndo_pin.study import preset
from ndo_pin.study.run import summarize
from ndo_pin.study.runs import run_sample
from ndo_pin.study.sampling import draw

ROOT = Path(__file__).resolve().parents[1]
SECTION = page("studies")


def _table(robot: str):
    return pq.read_table(ROOT / "docs" / "data" / f"study_{robot}.parquet")


def _same(a: object, b: object) -> bool:
    """Equal, floats to 1e-9 relative: NumPy, SciPy and Pinocchio releases round differently
    in the last bits (pin 4.1, NumPy 2.4 and SciPy 1.17 move these rows by up to 5e-15)."""
    if isinstance(a, float) and isinstance(b, float):
        return math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-12) or (math.isnan(a) and math.isnan(b))
    return a == b


# Columns of the compensated run, which a chaotic closed loop may move past 1e-9.
COMPENSATED = {"tracking_rmse_with", "improvement", "kept"}
NUDGES = tuple(k * 1e-15 for k in range(1, 9))  # relative changes of the observer's gain


def _tracking_under_nudges(robot: str, sample: int, label: str) -> np.ndarray:
    """The compensated run's tracking RMSE [rad] with the gain nudged by each of NUDGES."""
    spec = preset(robot)
    nominal = scenario_model(spec.base)
    drawn = draw(spec, sample, nominal)
    choice = next(o for o in spec.observers if o.label == label)
    return np.array(
        [
            run_metrics(
                simulate(
                    drawn.scenario,
                    True,
                    observer=choice.build(nominal, drawn.gain_scale * (1.0 + nudge)),
                    model=nominal,
                ),
                spec.base.transient,
            ).tracking_rmse_norm
            for nudge in NUDGES
        ]
    )


@pytest.mark.parametrize(("robot", "sample"), [("arm3r", 0), ("arm3r", 137), ("panda", 0)])
def test_committed_rows_are_what_the_code_computes(robot, sample):
    stored = [row for row in _table(robot).to_pylist() if row["sample"] == sample]
    fresh = run_sample(preset(robot), sample)
    assert [row["observer"] for row in fresh] == [row["observer"] for row in stored]
    for new, old in zip(fresh, stored, strict=True):
        assert set(new) == set(old)
        differ = {key for key in new if not _same(new[key], old[key])}
        assert differ <= COMPENSATED, (new["observer"], sorted(differ))
        if not differ:
            continue
        # The tracking differs beyond 1e-9: it must be within what last-bit changes of the
        # gain do to this sample's run, and the stored row must be self-consistent.
        nudged = np.append(
            _tracking_under_nudges(robot, sample, new["observer"]), new["tracking_rmse_with"]
        )
        spread = nudged.max() - nudged.min()
        assert spread > 1e-9 * nudged.max(), (new["observer"], "differs but is not sensitive")
        assert nudged.min() - spread <= old["tracking_rmse_with"] <= nudged.max() + spread
        assert_allclose(
            old["improvement"], old["tracking_rmse_without"] / old["tracking_rmse_with"], rtol=1e-12
        )
        assert old["kept"] == (old["improvement"] >= preset(robot).improvement_target)


def test_arm_table_is_the_summary_of_its_study():
    table = _table("arm3r")
    rows = table.to_pylist()
    names = {
        "NDO c=50": "NDO c = 50",
        "momentum K=45": "momentum K = 45",
        "DOB Q2 w=45": "DOB Q² ω = 45",
    }
    for label, stats in summarize(table).items():
        gains = [r["improvement"] for r in rows if r["observer"] == label]
        kept = round(stats["kept_share"] * stats["samples"])
        line = (
            f"| {names[label]} | {kept} / {stats['samples']} | {stats['improvement_median']:.1f}×"
            f" | {stats['improvement_p10']:.1f}× | {min(gains):.1f}×"
            f" | {stats['estimation_relative_median']:.3f} | {stats['settling_median_s']:.2f} s |"
        )
        assert line in SECTION


def test_panda_sentence_is_the_summary_of_its_study():
    summary = summarize(_table("panda"))
    ndo, momentum, dob = (summary[k] for k in ("NDO c=100", "momentum K=45", "DOB Q2 w=45"))
    worst = min(
        r["improvement"] for r in _table("panda").to_pylist() if r["observer"] == "NDO c=100"
    )
    prose = " ".join(SECTION.split())  # the sentence wraps over lines
    assert (
        f"keeps ≥ 5× in {round(ndo['kept_share'] * 200)} / 200 samples (median"
        f" {ndo['improvement_median']:.0f}×, 10th percentile {ndo['improvement_p10']:.0f}×,"
        f" worst {worst:.0f}×)"
    ) in prose
    assert (
        f"the momentum observer in {round(momentum['kept_share'] * 200)} / 200 (median"
        f" {momentum['improvement_median']:.1f}×) and the DOB in {round(dob['kept_share'] * 200)}"
        f" / 200 (median {dob['improvement_median']:.1f}×)"
    ) in prose
    errors = ", ".join(f"{s['estimation_relative_median']:.2f}" for s in (ndo, momentum, dob))
    assert (
        f"relative estimation errors {errors.rsplit(', ', 1)[0]} and {errors.rsplit(', ', 1)[1]}"
        in prose
    )
    assert np.isfinite(ndo["improvement_median"])
