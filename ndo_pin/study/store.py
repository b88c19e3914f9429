"""A study's folder: one Parquet part per finished chunk, so a rerun resumes where it stopped.

Layout of ``DIR``:

* ``study.json``: the spec's name and fingerprint; a folder belongs to one spec;
* ``parts/part-<first sample>.parquet``: the rows of one chunk, written to a temporary name
  and renamed when complete (a killed run leaves no half part behind);
* ``study.parquet``, ``study.csv``: the whole table, sorted by sample then observer order,
  written at the end.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterable, Sequence
from pathlib import Path

import pyarrow as pa
import pyarrow.csv as pa_csv
import pyarrow.parquet as pq

from ndo_pin.errors import InvalidInputError
from ndo_pin.study.spec import StudySpec

__all__ = [
    "claim_folder",
    "done_samples",
    "read_parts",
    "sorted_table",
    "write_part",
    "write_table",
]


def claim_folder(folder: Path, spec: StudySpec) -> None:
    """Create ``folder`` for ``spec``, or check that it already holds the same study.

    Raises:
        InvalidInputError: the folder holds the parts of another spec.
    """
    (folder / "parts").mkdir(parents=True, exist_ok=True)
    marker = folder / "study.json"
    mine = {"name": spec.name, "fingerprint": spec.fingerprint()}
    if marker.exists():
        theirs = json.loads(marker.read_text())
        if theirs.get("fingerprint") != mine["fingerprint"]:
            raise InvalidInputError(
                f"expected {folder} to hold study {mine['name']!r} (fingerprint"
                f" {mine['fingerprint']}) or nothing, got study {theirs.get('name')!r}"
                f" (fingerprint {theirs.get('fingerprint')}): use another folder"
            )
    else:
        marker.write_text(json.dumps(mine, indent=2) + "\n")


def _parts(folder: Path) -> list[Path]:
    return sorted((folder / "parts").glob("part-*.parquet"))


def done_samples(folder: Path) -> set[int]:
    """The sample indices already in the folder's parts."""
    done: set[int] = set()
    for part in _parts(folder):
        done.update(pq.read_table(part, columns=["sample"]).column("sample").to_pylist())
    return done


def write_part(folder: Path, rows: Sequence[dict]) -> Path:
    """Write one chunk's rows atomically; returns the part's path."""
    first = min(row["sample"] for row in rows)
    path = folder / "parts" / f"part-{first:07d}.parquet"
    temporary = path.with_suffix(".tmp")
    pq.write_table(pa.Table.from_pylist(list(rows)), temporary)
    os.replace(temporary, path)
    return path


def read_parts(folder: Path) -> list[pa.Table]:
    """Every part of the folder, as tables."""
    return [pq.read_table(part) for part in _parts(folder)]


def sorted_table(tables: Iterable[pa.Table], samples: int, observers: Sequence[str]) -> pa.Table:
    """Rows of samples 0 … samples−1, sorted by sample then by the observers' order."""
    table = pa.concat_tables(list(tables), promote_options="default")
    rows = [r for r in table.to_pylist() if r["sample"] < samples]
    order = {label: i for i, label in enumerate(observers)}
    rows.sort(key=lambda r: (r["sample"], order[r["observer"]]))
    return pa.Table.from_pylist(rows, schema=table.schema)


def write_table(folder: Path, table: pa.Table) -> tuple[Path, Path]:
    """``study.parquet`` and ``study.csv`` of the whole table."""
    parquet, csv = folder / "study.parquet", folder / "study.csv"
    pq.write_table(table, parquet)
    pa_csv.write_csv(table, csv)
    return parquet, csv
