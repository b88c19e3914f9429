"""A study's folder: one Parquet part per finished chunk, so a rerun resumes where it stopped.

Layout of ``DIR``:

* ``study.json``: the spec's name and fingerprint; a folder belongs to one spec;
* ``parts/part-<first sample>.parquet``: the rows of one chunk, written to a temporary name
  and renamed when complete (a killed run leaves no half part behind);
* ``study.parquet``, ``study.csv``: the whole table, sorted by sample then observer order,
  written at the end.

Every file is written to a temporary name and renamed, so a kill mid-write leaves the old
file or none. Reading trusts nothing: a marker that is not this JSON, a part that is not
Parquet or lacks the ``sample``/``observer`` columns is refused naming the file; a part
copied under another name (the same rows twice) counts once, and two parts that disagree on
a (sample, observer) row are refused.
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
        InvalidInputError: the folder holds the parts of another spec, a marker or a part
            that is not one.
    """
    parts = folder / "parts"
    if parts.exists() and not parts.is_dir():
        raise InvalidInputError(f"expected {parts} to be a folder of parts, but it is a file")
    marker = folder / "study.json"
    mine = {"name": spec.name, "fingerprint": spec.fingerprint()}
    if marker.exists():
        theirs = _marker(marker)
        if theirs.get("fingerprint") != mine["fingerprint"]:
            raise InvalidInputError(
                f"expected {folder} to hold study {mine['name']!r} (fingerprint"
                f" {mine['fingerprint']}) or nothing, got study {theirs.get('name')!r}"
                f" (fingerprint {theirs.get('fingerprint')}): use another folder"
            )
        parts.mkdir(parents=True, exist_ok=True)
    else:
        read_parts(folder)  # parts without a marker are checked before the folder is marked
        parts.mkdir(parents=True, exist_ok=True)
        _atomic(marker, lambda path: path.write_text(json.dumps(mine, indent=2) + "\n"))


def _marker(marker: Path) -> dict:
    """study.json as a dict with a string fingerprint, or a message naming the file."""
    try:
        theirs = json.loads(marker.read_text(encoding="utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise InvalidInputError(
            f"{marker}: expected a study marker (JSON with name and fingerprint), got a file"
            f" that is not JSON ({exc}): remove it or use another folder"
        ) from None
    if not isinstance(theirs, dict) or not isinstance(theirs.get("fingerprint"), str):
        raise InvalidInputError(
            f"{marker}: expected a JSON object with name and fingerprint, got {theirs!r:.80}:"
            " remove it or use another folder"
        )
    return theirs


def _atomic(path: Path, write) -> None:
    """``write(temporary)`` then rename onto ``path``: a kill leaves the old file or none."""
    temporary = path.with_name(f".{path.name}.tmp")
    try:
        write(temporary)
        os.replace(temporary, path)
    finally:
        temporary.unlink(missing_ok=True)


def _parts(folder: Path) -> list[Path]:
    return sorted((folder / "parts").glob("part-*.parquet"))


def _read(part: Path, columns: list[str] | None = None) -> pa.Table:
    """One part, refused with its name if it is not a study's Parquet part."""
    try:
        if not part.is_file():
            raise OSError("not a regular file")
        kinds = {field.name: field.type for field in pq.read_schema(part)}
        if not pa.types.is_integer(kinds.get("sample", pa.null())) or not pa.types.is_string(
            kinds.get("observer", pa.null())
        ):
            raise InvalidInputError(
                f"{part}: expected a study's part with integer 'sample' and string 'observer'"
                f" columns, got columns { {k: str(v) for k, v in kinds.items()} }"
            )
        return pq.read_table(part, columns=columns)
    except (pa.ArrowException, OSError) as exc:
        raise InvalidInputError(
            f"{part}: expected a Parquet part of a study, got an unreadable file ({exc}):"
            " remove it and rerun"
        ) from None


def done_samples(folder: Path) -> set[int]:
    """The sample indices already in the folder's parts.

    Raises:
        InvalidInputError: a part that is not one (see the module docstring).
    """
    done: set[int] = set()
    for part in _parts(folder):
        done.update(_read(part, ["sample"]).column("sample").to_pylist())
    return done


def write_part(folder: Path, rows: Sequence[dict]) -> Path:
    """Write one chunk's rows atomically; returns the part's path."""
    first = min(row["sample"] for row in rows)
    path = folder / "parts" / f"part-{first:07d}.parquet"
    _atomic(path, lambda temporary: pq.write_table(pa.Table.from_pylist(list(rows)), temporary))
    return path


def read_parts(folder: Path) -> list[pa.Table]:
    """Every part of the folder, as tables, each (sample, observer) row once.

    Raises:
        InvalidInputError: a part that is not one, or two parts with different rows for the
            same (sample, observer).
    """
    seen: dict[tuple, tuple[Path, dict]] = {}
    tables: list[pa.Table] = []
    for part in _parts(folder):
        table, keep = _read(part), []
        if tables and table.column_names != tables[0].column_names:
            raise InvalidInputError(
                f"{part}: expected the columns of the other parts {tables[0].column_names},"
                f" got {table.column_names}: remove the part that does not belong and rerun"
            )
        for k, row in enumerate(table.to_pylist()):
            key = (row["sample"], row["observer"])
            if key not in seen:
                seen[key] = (part, row)
                keep.append(k)
            elif not _same_row(seen[key][1], row):
                raise InvalidInputError(
                    f"expected one row per (sample, observer), got two different rows for"
                    f" sample {key[0]}, observer {key[1]!r} in {seen[key][0]} and {part}:"
                    " remove the part that does not belong and rerun"
                )
        tables.append(table.take(pa.array(keep, type=pa.int64())))
    return tables


def _same_row(a: dict, b: dict) -> bool:
    return a.keys() == b.keys() and all(
        a[k] == b[k] or (a[k] != a[k] and b[k] != b[k]) for k in a
    )  # NaN equals NaN here


def sorted_table(tables: Iterable[pa.Table], samples: int, observers: Sequence[str]) -> pa.Table:
    """Rows of samples 0 … samples−1, sorted by sample then by the observers' order.

    Raises:
        InvalidInputError: a row of an observer not in ``observers`` (a foreign part).
    """
    table = pa.concat_tables(list(tables), promote_options="default")
    rows = [r for r in table.to_pylist() if r["sample"] < samples]
    order = {label: i for i, label in enumerate(observers)}
    unknown = sorted({r["observer"] for r in rows} - order.keys())
    if unknown:
        raise InvalidInputError(
            f"expected rows of the observers {list(observers)}, got rows of {unknown}: the"
            " folder holds parts of another study"
        )
    rows.sort(key=lambda r: (r["sample"], order[r["observer"]]))
    return pa.Table.from_pylist(rows, schema=table.schema)


def write_table(folder: Path, table: pa.Table) -> tuple[Path, Path]:
    """``study.parquet`` and ``study.csv`` of the whole table, each written atomically."""
    parquet, csv = folder / "study.parquet", folder / "study.csv"
    _atomic(parquet, lambda path: pq.write_table(table, path))
    _atomic(csv, lambda path: pa_csv.write_csv(table, path))
    return parquet, csv
