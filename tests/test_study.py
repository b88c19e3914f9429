"""Robustness studies: seeded draws, identical tables on any scheduler, resume after a kill.

One Dask LocalCluster (2 worker processes) serves the whole module; the studies are tiny
(1.2 s runs, a few samples) so the module stays near 40 s.
"""

from __future__ import annotations

import dataclasses
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from ndo_pin.cli import main
from ndo_pin.errors import InvalidInputError, MissingDependencyError
from ndo_pin.sim.simulate import nominal_model
from ndo_pin.study import Range, draw, preset, run_study, summarize
from ndo_pin.study.execution import check_scheduler, run_tasks

ROOT = Path(__file__).resolve().parents[1]
# The tiny study, also built by the killed subprocess: keep the two in step.
TINY = (
    "import dataclasses; from ndo_pin.study import preset;"
    " spec = preset('arm3r', seed=7);"
    " spec = dataclasses.replace(spec, name='tiny',"
    " base=dataclasses.replace(spec.base, duration=1.2, transient=0.5))"
)


def same(a, b) -> bool:
    """Tables equal, NaN equal to NaN (pyarrow's ``equals`` says NaN != NaN)."""

    def key(table):
        return [{k: "nan" if v != v else v for k, v in row.items()} for row in table.to_pylist()]

    return a.schema.equals(b.schema) and key(a) == key(b)


def tiny_spec():
    namespace: dict = {}
    exec(TINY, namespace)
    return namespace["spec"]


@pytest.fixture(scope="module")
def serial():
    return run_study(tiny_spec(), 4, progress=False)


@pytest.fixture(scope="module")
def cluster():
    distributed = pytest.importorskip("distributed")
    import logging

    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
        silence_logs=logging.ERROR,
    ) as local:  # fmt: skip
        yield local.scheduler_address


def test_draws_are_seeded_per_sample_and_inside_their_ranges():
    spec = tiny_spec()
    nominal = nominal_model("arm3r")
    a, b = draw(spec, 3, nominal), draw(spec, 3, nominal)
    assert a.parameters == b.parameters and draw(spec, 4, nominal).parameters != a.parameters
    p = a.parameters
    assert p["model_error"] <= spec.model_error
    assert 0.0 <= p["payload_kg"] <= 3.0 and 0.0 <= p["velocity_noise"] <= 0.005
    true = a.scenario.plant_model
    for body in range(1, nominal.njoints):
        ratio = true.inertias[body].mass / nominal.inertias[body].mass
        assert ratio == pytest.approx(p[f"mass_scale_{body}"], rel=1e-12)
        assert abs(ratio - 1.0) <= spec.model_error
    assert nominal.inertias[1].mass == 2.0  # the nominal model is untouched
    panda = draw(preset("panda"), 0, nominal_model("panda_arm")).parameters
    assert "coulomb_7" in panda and "mass_scale_7" in panda
    with pytest.raises(InvalidInputError, match="low <= high"):
        Range(2.0, 1.0)


def test_table_has_one_row_per_sample_and_observer(serial):
    table = serial.table
    assert table.num_rows == 4 * 3 and serial.computed == 4
    rows = table.to_pylist()
    assert [r["sample"] for r in rows] == [0, 0, 0, 1, 1, 1, 2, 2, 2, 3, 3, 3]
    assert rows[0]["observer"] == "NDO c=50" and all(r["status"] == "ok" for r in rows)
    for r in rows:
        np.testing.assert_allclose(
            r["improvement"], r["tracking_rmse_without"] / r["tracking_rmse_with"], rtol=1e-12
        )
    ndo = summarize(table, 5.0)["NDO c=50"]
    gains = [r["improvement"] for r in rows if r["observer"] == "NDO c=50"]
    assert ndo["kept_share"] == np.mean(np.array(gains) >= 5.0)
    assert ndo["improvement_median"] == pytest.approx(np.median(gains), rel=1e-12)


def test_cluster_and_processes_give_the_serial_table(serial, cluster):
    spec = tiny_spec()
    on_cluster = run_study(spec, 4, scheduler=cluster, chunk_size=1, progress=False)
    assert same(on_cluster.table, serial.table)
    pooled = run_study(spec, 4, scheduler="processes", chunk_size=3, progress=False)
    assert same(pooled.table, serial.table)
    squares = sorted(run_tasks(pow, [(i, 2) for i in range(5)], cluster))
    assert squares == [(i, i * i) for i in range(5)]


def test_killed_run_resumes_to_the_uninterrupted_table(tmp_path, serial):
    out = tmp_path / "study"
    code = f"{TINY}; from ndo_pin.study import run_study; run_study(spec, 4, {str(out)!r}," \
        " chunk_size=1, progress=False)"  # fmt: skip
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    child = subprocess.Popen([sys.executable, "-c", code], env=env)
    try:
        deadline = time.monotonic() + 120.0
        while not list((out / "parts").glob("*.parquet")) and time.monotonic() < deadline:
            assert child.poll() is None, "the study ended before it could be killed"
            time.sleep(0.05)
    finally:
        child.send_signal(signal.SIGKILL)
        child.wait()
    landed = len(list((out / "parts").glob("*.parquet")))
    assert 1 <= landed < 4 and not (out / "study.parquet").exists()
    resumed = run_study(tiny_spec(), 4, out, chunk_size=1, progress=False)
    assert resumed.computed == 4 - landed
    assert same(resumed.table, serial.table)
    assert same(pq.read_table(out / "study.parquet"), serial.table)
    assert (out / "study.csv").read_text().count("\n") == 4 * 3 + 1
    again = run_study(tiny_spec(), 4, out, progress=False, figure=False)
    assert again.computed == 0 and same(again.table, serial.table)


def test_a_folder_holds_one_study(tmp_path):
    run_study(tiny_spec(), 1, tmp_path, progress=False, figure=False)
    other = dataclasses.replace(tiny_spec(), seed=8)
    with pytest.raises(InvalidInputError, match="to hold study 'tiny'.*use another folder"):
        run_study(other, 1, tmp_path, progress=False)


def test_schedulers_are_checked(monkeypatch):
    with pytest.raises(InvalidInputError, match="expected a scheduler in"):
        check_scheduler("threads")
    monkeypatch.setitem(sys.modules, "distributed", None)  # as if Dask were not installed
    with pytest.raises(MissingDependencyError, match=r"pip install 'ndo_pin\[dask\]'"):
        check_scheduler("local")


def test_cli_writes_the_table_and_says_how_to_install_dask(tmp_path, monkeypatch, capsys):
    out = tmp_path / "cli"
    assert main(["study", "--samples", "2", "--out", str(out), "--chunk-size", "1"]) == 0
    printed = capsys.readouterr().out
    assert "NDO c=50" in printed and "2 samples (2 run now)" in printed
    for name in ("study.parquet", "study.csv", "study.png"):
        assert (out / name).stat().st_size > 0
    assert pq.read_table(out / "study.parquet").num_rows == 2 * 3
    monkeypatch.setitem(sys.modules, "distributed", None)
    code = main(["study", "--samples", "2", "--out", str(out), "--scheduler", "local"])
    assert code == 2
    assert "pip install 'ndo_pin[dask]'" in capsys.readouterr().err


def _synthetic_run(error: np.ndarray, f_dis: np.ndarray, dt: float):
    from types import SimpleNamespace

    time = np.arange(len(f_dis)) * dt
    return SimpleNamespace(time=time, dt=dt, f_dis=f_dis, estimates={"x": f_dis - error})


def test_estimation_columns_match_their_closed_forms():
    from ndo_pin.study.runs import SETTLING_FRACTION, SETTLING_WINDOW, _estimation

    # A constant f_dis = (3, 4) N·m (norm 5) and an error decaying as e^(−t/τ): the 50 ms
    # trailing mean of the error's norm is 5·e^(−t/τ)·A, A = mean_i e^(i·dt/τ), i < 50.
    dt, tau = 1e-3, 0.2
    time = np.arange(2001) * dt
    f_dis = np.tile([3.0, 4.0], (len(time), 1))
    decay = np.exp(-time / tau)
    columns = _estimation(_synthetic_run(f_dis * decay[:, None], f_dis, dt), "x", 0.5)
    width = round(SETTLING_WINDOW / dt)
    mean_norm = 5.0 * decay * np.mean(np.exp(np.arange(width) * dt / tau))
    settling = time[np.argmax(mean_norm <= SETTLING_FRACTION * 5.0)]
    assert 0.3 < settling < 0.4
    assert columns["settling_s"] == pytest.approx(settling, abs=1e-12)
    rmse = 5.0 * np.sqrt(np.mean(decay[time >= 0.5] ** 2))
    np.testing.assert_allclose(columns["estimation_rmse"], rmse, rtol=1e-12)
    np.testing.assert_allclose(columns["estimation_relative"], rmse / 5.0, rtol=1e-12)

    # White error of σ per joint: Δ(error) has σ√2, so estimate_noise is ‖σ‖ (to 2 %).
    sigma = np.array([0.1, 0.2])
    noise = np.random.default_rng(3).normal(0.0, 1.0, (len(time) * 10, 2)) * sigma
    f_dis = np.ones_like(noise)
    columns = _estimation(_synthetic_run(noise, f_dis, dt), "x", 0.0)
    np.testing.assert_allclose(columns["estimate_noise"], np.linalg.norm(sigma), rtol=0.02)
    assert columns["settling_s"] == 0.0  # the mean of white noise sits inside the band


def test_observer_choices_and_specs_name_what_is_wrong():
    from ndo_pin.study.spec import ObserverChoice

    spec = tiny_spec()
    with pytest.raises(InvalidInputError, match=r"observer kind in .*got 'luenberger'"):
        ObserverChoice("x", "luenberger", 1.0)  # "kalman" is one since issue 25
    with pytest.raises(InvalidInputError, match=r"gain > 0 for 'x', got nan"):
        ObserverChoice("x", "ndo", float("nan"))
    twice = (spec.observers[0], spec.observers[0])
    label = spec.observers[0].label
    for change, message in [
        ({"observers": ()}, r"distinct observer labels, got \[\]"),
        ({"observers": twice}, rf"distinct observer labels, got \['{label}', '{label}'\]"),
        ({"model_error": 1.0}, "0 <= model_error < 1, got 1.0"),
        ({"payload": Range(-1.0, 1.0)}, "payload masses >= 0"),
        ({"gain_scale": Range(0.0, 1.0)}, "gain_scale > 0"),
    ]:
        with pytest.raises(InvalidInputError, match=message):
            dataclasses.replace(spec, **change)
    # The NDO at gain × scale: the scale reaches the observer (Y = c·X, X fixed).
    model = nominal_model("arm3r")
    base, scaled = (ObserverChoice("n", "ndo", 40.0).build(model, s) for s in (1.0, 1.5))
    np.testing.assert_allclose(scaled.gain, 1.5 * base.gain, rtol=1e-14, atol=0.0)


@pytest.mark.parametrize(
    ("samples", "chunk_size", "message"),
    [
        (0, 1, "samples as an integer >= 1, got 0"),
        (True, 1, "samples as an integer >= 1, got True"),
        (2, 1.5, "chunk_size as an integer >= 1, got 1.5"),
    ],
)
def test_run_study_counts_are_integers(samples, chunk_size, message):
    with pytest.raises(InvalidInputError, match=message):
        run_study(tiny_spec(), samples, chunk_size=chunk_size, progress=False)
