"""The payload sweep: executors give the serial result; bad payloads are refused.

The default sweep (0 … 5 kg, 10 s each, with and without NDO) is checked where it is run
anyway, in notebooks/01_paper_reproduction (``reproduce`` runs it): the improvement at every
payload, overall (≥ 19×) and per joint (> 5×), the error without NDO growing with the load,
and the README's table of it, line for line. Running it here too took 15–35 s.
"""

from __future__ import annotations

from concurrent.futures import ProcessPoolExecutor

import pytest

from ndo_pin.errors import InvalidInputError
from ndo_pin.sim.sweep import sweep_row
from ndo_pin.study.sweep import check_payloads, payload_sweep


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
