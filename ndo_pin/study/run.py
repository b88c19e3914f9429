"""Run a study: draw N samples, run them in chunks on a scheduler, keep every chunk on disk.

``run_study(spec, samples, out_dir, scheduler)`` splits the samples not yet in ``out_dir``
into chunks, runs them (``execution.run_tasks``) with a tqdm bar, writes each chunk's rows
as a Parquet part the moment it arrives (``store``), and ends with the whole table, sorted,
as Parquet and CSV (and the figure, ``study.figure``). Killed and rerun into the same
folder, it computes only the samples whose chunk had not landed. Each sample is seeded by
its index, so the table is the same whatever ran it and however it was cut into chunks.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from concurrent.futures import Executor
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pyarrow as pa
from tqdm import tqdm

from ndo_pin.checks import finite_number, integer
from ndo_pin.errors import InvalidInputError
from ndo_pin.folders import output_folder
from ndo_pin.study import store
from ndo_pin.study.execution import check_scheduler, run_tasks
from ndo_pin.study.runs import run_chunk
from ndo_pin.study.spec import StudySpec

__all__ = ["StudyResult", "run_study", "summarize"]

_SUMMARIZED = ("observer", "improvement", "estimation_relative", "settling_s", "status")


@dataclass(frozen=True)
class StudyResult:
    """A finished study.

    Attributes:
        table: one row per sample × observer (columns: ``ndo_pin.study.runs``).
        out_dir: the folder written (``None`` if nothing was).
        files: the table's Parquet and CSV files and the figure.
        computed: samples run by this call; the others came from the folder's parts.
        elapsed_s: wall time of this call [s].
    """

    table: pa.Table
    out_dir: Path | None
    files: tuple[Path, ...]
    computed: int
    elapsed_s: float


def run_study(
    spec: StudySpec,
    samples: int,
    out_dir: str | Path | None = None,
    scheduler: str | Executor = "serial",
    chunk_size: int = 10,
    workers: int = 2,
    progress: bool = True,
    figure: bool = True,
) -> StudyResult:
    """Draw and run samples 0 … samples−1 of ``spec``.

    Args:
        spec: what to draw and run.
        samples: how many, ≥ 1.
        out_dir: the study's folder (resumed if it holds parts of the same spec); ``None``
            keeps everything in memory.
        scheduler: ``"serial"``, ``"processes"``, ``"local"``, a Dask address or an
            Executor (``ndo_pin.study.execution``).
        chunk_size: samples per task, ≥ 1.
        workers: processes of ``"processes"`` and ``"local"``.
        progress: a tqdm bar on the terminal.
        figure: also write ``study.png`` (with ``out_dir``).

    Raises:
        InvalidInputError: bad counts, not a spec, an ``out_dir`` that is a file or cannot be
            written, or a folder holding another spec's study or unreadable parts.
        MissingDependencyError: a Dask scheduler without Dask installed.
    """
    start = time.perf_counter()
    samples, chunk_size = integer("samples", samples, 1), integer("chunk_size", chunk_size, 1)
    check_scheduler(scheduler)
    if not isinstance(spec, StudySpec):
        raise InvalidInputError(f"expected spec as a StudySpec, got {type(spec).__name__}")
    folder = None if out_dir is None else output_folder(out_dir, "out_dir")
    done: set[int] = set()
    if folder is not None:
        store.claim_folder(folder, spec)
        done = store.done_samples(folder)
    remaining = [i for i in range(samples) if i not in done]
    chunks = [tuple(remaining[i : i + chunk_size]) for i in range(0, len(remaining), chunk_size)]
    tables = [] if folder is None else store.read_parts(folder)
    bar = tqdm(total=len(remaining), desc=spec.name, unit="sample", disable=not progress)
    with bar:
        for index, rows in run_tasks(run_chunk, [(spec, c) for c in chunks], scheduler, workers):
            if folder is not None:
                store.write_part(folder, rows)
            tables.append(pa.Table.from_pylist(rows))
            bar.update(len(chunks[index]))
    table = store.sorted_table(tables, samples, [o.label for o in spec.observers])
    files: list[Path] = []
    if folder is not None:
        files += store.write_table(folder, table)
        if figure:
            from ndo_pin.study.figure import study_figure

            path = folder / "study.png"
            study_figure(table, spec).savefig(path, dpi=90)
            files.append(path)
    return StudyResult(table, folder, tuple(files), len(remaining), time.perf_counter() - start)


def summarize(table: pa.Table, target: float = 5.0) -> dict[str, Mapping[str, float]]:
    """Per observer: samples, share kept (improvement ≥ target), median and 10th percentile
    of the improvement, median relative estimation error, median settling, diverged count.

    Raises:
        InvalidInputError: ``table`` not a pyarrow Table, or ``target`` not a finite number.
    """
    if not isinstance(table, pa.Table):
        raise InvalidInputError(f"expected table as a pyarrow.Table, got {type(table).__name__}")
    target = finite_number("target", target)
    missing = [c for c in _SUMMARIZED if c not in table.column_names]
    if missing:
        raise InvalidInputError(f"expected a study's table, got one without columns {missing}")
    rows = table.to_pylist()
    summary = {}
    for label in dict.fromkeys(r["observer"] for r in rows):
        mine = [r for r in rows if r["observer"] == label]
        gain = np.array([r["improvement"] for r in mine], float)
        finite = gain[np.isfinite(gain)]
        settle = np.array([r["settling_s"] for r in mine], float)
        summary[label] = {
            "samples": len(mine),
            "kept_share": float(np.mean(np.nan_to_num(gain, nan=0.0) >= target)),
            "improvement_median": float(np.median(finite)) if finite.size else math.nan,
            "improvement_p10": float(np.percentile(finite, 10)) if finite.size else math.nan,
            "estimation_relative_median": float(
                np.median([r["estimation_relative"] for r in mine])
            ),
            "settling_median_s": float(np.nanmedian(settle)) if np.isfinite(settle).any()
            else math.nan,
            "diverged": sum(r["status"] != "ok" for r in mine),
        }  # fmt: skip
    return summary
