"""The payload sweep: improvement at every payload, and executors give the serial result."""

from __future__ import annotations

from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest

from ndo_pin.errors import InvalidInputError
from ndo_pin.sim.sweep import DEFAULT_PAYLOADS, sweep_row
from ndo_pin.study.sweep import check_payloads, payload_sweep


@pytest.fixture(scope="module")
def default_rows():
    return payload_sweep()  # 0 … 5 kg, 10 s each, with and without NDO: ≈ 7 s


def test_ndo_improves_tracking_at_every_payload(default_rows):
    rows = default_rows
    assert [row.payload_kg for row in rows] == list(DEFAULT_PAYLOADS)
    improvement = np.array([row.improvement for row in rows])
    # Issue target 5× in the joint-norm RMSE; measured 19–37×.
    assert improvement.min() > 10.0, improvement
    per_joint = np.array(
        [np.divide(r.without.tracking_rmse_rad, r.with_ndo.tracking_rmse_rad) for r in rows]
    )
    assert per_joint.min() > 5.0, per_joint  # measured ≥ 8 (joint 2 at 0 kg)
    # A heavier unknown load hurts the uncompensated arm more: the error grows 0 → 5 kg.
    assert rows[-1].rmse_without_rad > 2.0 * rows[0].rmse_without_rad


def test_readme_sweep_table_is_what_the_sweep_gives(default_rows):
    from pathlib import Path

    from ndo_pin.reproduction.report import format_table

    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text().splitlines()
    lines = format_table({}, default_rows).splitlines()[2:]  # the sweep's header and rows
    assert len(lines) == 1 + len(DEFAULT_PAYLOADS)
    for line in lines:
        assert line in readme, line


def test_process_pool_gives_the_serial_result():
    payloads, duration = (0.5, 4.0), 1.5
    serial = payload_sweep(payloads, duration=duration)
    with ProcessPoolExecutor(max_workers=2) as pool:
        pooled = payload_sweep(payloads, scheduler=pool, duration=duration)
    processes = payload_sweep(payloads, scheduler="processes", duration=duration)
    assert [row.to_dict() for row in processes] == [row.to_dict() for row in serial]
    assert [row.to_dict() for row in pooled] == [row.to_dict() for row in serial]


def test_sweep_rejects_negative_payloads():
    with pytest.raises(InvalidInputError, match="payload masses >= 0"):
        payload_sweep([1.0, -2.0])
    with pytest.raises(InvalidInputError, match="payload mass >= 0"):
        sweep_row(-1.0)
    with pytest.raises(InvalidInputError, match="payload mass \\[kg\\] as a real number, got 'x'"):
        sweep_row("x")
    with pytest.raises(InvalidInputError, match="finite payload mass \\[kg\\], got nan"):
        sweep_row(float("nan"))


@pytest.mark.parametrize(
    ("payloads", "message"),
    [
        (["one"], r"payload masses in kg, got \['one'\]"),
        (3.0, "payload masses in kg, got 3.0"),
        ([], r"finite payload masses >= 0, got \[\]"),
        ([1.0, float("nan")], r"finite payload masses >= 0, got \[1.0, nan\]"),
    ],
)
def test_sweep_says_which_payloads_are_bad_before_running(payloads, message):
    with pytest.raises(InvalidInputError, match=message):
        payload_sweep(payloads)
    assert check_payloads((0, 2.5)) == [0.0, 2.5]
