"""``live --observer smo|kalman|fdo``: the family's observers in franky-sim's 1 kHz loop, end to
end (the run folder written, the push found). WAITS ON REAL TIME: about 9 s per observer."""

from __future__ import annotations

import re

import pytest

from ndo_pin.residual.contacts_csv import read_contacts_csv

NAMES = {"smo": "SlidingModeObserver", "kalman": "KalmanDisturbanceObserver",
         "fdo": "FilteredDynamicsObserver"}  # fmt: skip


@pytest.mark.parametrize("observer", sorted(NAMES))
def test_each_observer_runs_live_and_finds_the_push(observer, tmp_path, capsys):
    pytest.importorskip("franky", reason="franky-control has wheels for Linux x86_64 only")
    pytest.importorskip("franky_sim", reason="franky-sim is not installed")
    from ndo_pin.cli import main

    out = tmp_path / "run"
    # seed 3: an 18.7 N push on link 7; the SMO's chattering residual (docs/observers.md)
    # sets its thresholds high enough to miss the 10 N push of the default seed at times
    argv = ["live", "--sim", "--duration", "4", "--quiet", "0.5", "--sim-pushes", "1",
            "--seed", "3", "--observer", observer, "--out", str(out)]  # fmt: skip
    assert main(argv) == 0
    printed = capsys.readouterr().out
    assert f"hold for 4 s: {NAMES[observer]}" in printed
    (pushed,) = re.findall(r"will push \S+ with [\d.]+ N at ([\d.]+) s for ([\d.]+) s", printed)
    start, duration = map(float, pushed)
    contacts = read_contacts_csv(out / "contacts.csv")
    assert len(contacts) == 1, printed
    delay = contacts[0].start - start
    print(f"{observer}: push found {1000 * delay:.0f} ms after its start")
    assert 0.0 <= delay <= 0.05 and contacts[0].end >= start + 0.5 * duration
    for name in ("log.parquet", "estimate.parquet", "estimate.png", "replay.html"):
        assert (out / name).is_file(), name
