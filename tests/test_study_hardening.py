"""A study's arguments and folder (issue 18): bad specs refused when built, not when run;
a folder's files trusted only once read; writes atomic; a pool's workers die with the caller.

The runs are one sample of a 1.2 s arm3r study (about 3 s each, serial).
"""

from __future__ import annotations

import dataclasses
import json
import os
import pathlib
import socket

import pyarrow as pa
import pyarrow.parquet as pq
import pytest

import ndo_pin
from ndo_pin.errors import InvalidInputError
from ndo_pin.study import (
    ObserverChoice,
    Range,
    draw,
    payload_sweep,
    perturbed_model,
    preset,
    run_study,
    store,
    summarize,
)
from ndo_pin.study.execution import check_scheduler, run_tasks


def tiny():
    spec = preset("arm3r", seed=7)
    base = dataclasses.replace(spec.base, duration=1.2, transient=0.5)
    return dataclasses.replace(spec, name="tiny", base=base)


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    """A finished one-sample study folder (copied by the tests that spoil it)."""
    out = tmp_path_factory.mktemp("study")
    run_study(tiny(), 1, out, progress=False, figure=False)
    return out


def _copy(src, dst):
    for path in src.rglob("*"):
        target = dst / path.relative_to(src)
        if path.is_dir():
            target.mkdir(parents=True, exist_ok=True)
        else:
            target.parent.mkdir(parents=True, exist_ok=True)
            target.write_bytes(path.read_bytes())
    return dst


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda: Range("a", 1), "the range's low as a real number, got 'a'"),
        (lambda: Range(0, None), "the range's high as a real number, got None"),
        (lambda: Range(2, 1), "finite low <= high, got 2, 1"),
        (lambda: ObserverChoice("x", "ndo", "a"), "the gain of 'x' as a real number, got 'a'"),
        (lambda: ObserverChoice(5, "ndo", 1.0), "observer label as a string, got 5"),
        (lambda: dataclasses.replace(tiny(), model_error="a"), "model_error as a real number"),
        (lambda: dataclasses.replace(tiny(), seed=-1), "seed as an integer >= 0, got -1"),
        (lambda: dataclasses.replace(tiny(), seed=1.5), "seed as an integer >= 0, got 1.5"),
        (lambda: dataclasses.replace(tiny(), coulomb=(0, 1)), r"coulomb as a Range\(low, high\)"),
        (lambda: dataclasses.replace(tiny(), improvement_target=0), "improvement_target > 0"),
        (lambda: dataclasses.replace(tiny(), observers="ndo"), "observers as a tuple of Obs"),
        (lambda: dataclasses.replace(tiny(), base="arm3r"), "base as a Scenario, got str"),
        (lambda: draw(tiny(), -1, ndo_pin.load_model("arm3r")), "index as an integer >= 0"),
        (lambda: draw(tiny(), 0, "arm3r"), "nominal as a pinocchio.Model, got 'arm3r'"),
        (lambda: payload_sweep([1.0], duration="a"), "duration.*as a real number, got 'a'"),
        (lambda: payload_sweep([1.0], duration=-1.0), r"duration \[s\] > 0 or None, got -1.0"),
        (lambda: summarize(pa.table({"x": [1]}), target="a"), "target as a real number"),
        (lambda: summarize(pa.table({"x": [1]})), "a study's table, got one without columns"),
        (lambda: run_study("spec", 1), "spec as a StudySpec, got str"),
    ],
)
def test_a_bad_spec_or_argument_is_refused_when_given(make, match):
    with pytest.raises(InvalidInputError, match=match):
        make()


def test_perturbed_model_factors_are_positive_and_one_per_body(arm3r):
    ones = [1.0, 1.0, 1.0]
    with pytest.raises(InvalidInputError, match=r"mass as a positive .* \(3,\), got \[-1, 1, 1\]"):
        perturbed_model(arm3r, [-1, 1, 1], ones, ones)
    with pytest.raises(InvalidInputError, match=r"inertia as a positive .* \(3,\), got \[1, 1\]"):
        perturbed_model(arm3r, ones, ones, [1, 1])
    doubled = perturbed_model(arm3r, 2.0, ones, ones)  # a scalar applies to every body
    assert [doubled.inertias[i].mass for i in (1, 2, 3)] == pytest.approx(
        [2 * arm3r.inertias[i].mass for i in (1, 2, 3)], rel=1e-15
    )


def test_out_dir_that_is_a_file(tmp_path):
    path = tmp_path / "file"
    path.write_text("x")
    with pytest.raises(InvalidInputError, match="out_dir to be a folder, but .* is a file"):
        run_study(tiny(), 1, path, progress=False)


@pytest.mark.parametrize(
    ("content", "match"),
    [
        (b"", "study.json: expected a study marker .* not JSON"),
        (b"[1, 2]", r"study.json: expected a JSON object .* got \[1, 2\]"),
        (b"\xff\xfe\x00", "study.json: expected a study marker .* not JSON"),
        (b'{"fingerprint": 5}', "study.json: expected a JSON object with name and fingerprint"),
    ],
)
def test_a_spoilt_marker_is_named(folder, tmp_path, content, match):
    out = _copy(folder, tmp_path / "copy")
    (out / "study.json").write_bytes(content)
    with pytest.raises(InvalidInputError, match=match):
        run_study(tiny(), 1, out, progress=False)


@pytest.mark.parametrize(
    ("content", "match"),
    [
        (b"", "part-0000009.parquet: expected a Parquet part of a study, got an unreadable"),
        (b"PAR1garbagePAR1", "part-0000009.parquet: expected a Parquet part"),
        ("foreign", r"part-0000009.parquet: expected a study's part with integer 'sample'"),
    ],
)
def test_a_garbage_or_foreign_part_is_named(folder, tmp_path, content, match):
    out = _copy(folder, tmp_path / "copy")
    part = out / "parts" / "part-0000009.parquet"
    if content == "foreign":
        pq.write_table(pa.table({"t": [0.0, 1.0], "q": [1.0, 2.0]}), part)
    else:
        part.write_bytes(content)
    with pytest.raises(InvalidInputError, match=match):
        run_study(tiny(), 1, out, progress=False)


def test_a_part_copied_under_another_name_counts_once(folder, tmp_path):
    out = _copy(folder, tmp_path / "copy")
    (out / "parts" / "part-0000000.parquet").rename(out / "parts" / "part-0000005.parquet")
    (out / "parts" / "part-0000009.parquet").write_bytes(
        (out / "parts" / "part-0000005.parquet").read_bytes()
    )
    result = run_study(tiny(), 1, out, progress=False, figure=False)
    assert result.computed == 0
    assert result.table.num_rows == len(tiny().observers)  # not twice as many
    # two parts that disagree on a row: refused, both named
    table = pq.read_table(out / "parts" / "part-0000009.parquet")
    changed = table.set_column(
        table.column_names.index("improvement"), "improvement", pa.array([1.0] * len(table))
    )
    pq.write_table(changed, out / "parts" / "part-0000009.parquet")
    with pytest.raises(InvalidInputError, match=r"two different rows for sample 0, .*0005.*0009"):
        run_study(tiny(), 1, out, progress=False)


def test_every_file_of_a_study_is_written_atomically(tmp_path, monkeypatch):
    out = tmp_path / "s"
    out.mkdir()

    def killed(*args, **kwargs):
        raise KeyboardInterrupt  # as a kill would land in the middle of the write

    def half_written(path, text, *args, **kwargs):
        path.open("w").write(text[:5])  # the first bytes reach the disk, then the kill
        raise KeyboardInterrupt

    monkeypatch.setattr(pathlib.Path, "write_text", half_written)
    with pytest.raises(KeyboardInterrupt):
        store.claim_folder(out, tiny())
    monkeypatch.undo()
    assert sorted(p.name for p in out.iterdir()) == ["parts"]  # no half study.json
    store.claim_folder(out, tiny())
    json.loads((out / "study.json").read_text())
    monkeypatch.setattr(pq, "write_table", killed)
    with pytest.raises(KeyboardInterrupt):
        store.write_table(out, pa.table({"sample": [0]}))
    with pytest.raises(KeyboardInterrupt):
        store.write_part(out, [{"sample": 0, "observer": "x"}])
    left = sorted(p.name for p in out.rglob("*"))
    assert left == ["parts", "study.json"], left


def test_an_unreachable_dask_address_is_refused_at_once():
    pytest.importorskip("distributed")
    with socket.socket() as s:  # a port nothing listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    with pytest.raises(InvalidInputError, match=rf"listening at tcp://127.0.0.1:{port}, but"):
        check_scheduler(f"tcp://127.0.0.1:{port}")
    with pytest.raises(InvalidInputError, match="no host or port"):
        check_scheduler("tcp://nohost")


def _worker_pid(_):
    return os.getpid()


def _fails(_):
    raise ValueError("boom")


def test_a_failed_task_leaves_no_pool_worker():
    with pytest.raises(ValueError, match="boom"):
        list(run_tasks(_fails, [(1,), (2,)], "processes", 2))
    pids = {pid for _, pid in run_tasks(_worker_pid, [(1,), (2,), (3,)], "processes", 2)}
    assert os.getpid() not in pids and pids
    for pid in pids:  # the pool was shut down: its workers are gone
        assert not os.path.exists(f"/proc/{pid}") or _zombie(pid)


def _zombie(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as stat:
            return stat.read().rsplit(")", 1)[1].split()[0] == "Z"
    except OSError:
        return True
