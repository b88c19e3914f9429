"""Writing an ``Estimate``: CSV (t, f_hat_<joint>) and Parquet, with the observer's settings.

The CSV starts with a comment line ``# ndo_pin Estimate {json}`` holding the observer's name
and settings; Parquet keeps the same JSON in its metadata (``ndo_pin.estimate``). Values are
written exactly (shortest round-trip decimals; float64).
"""

from __future__ import annotations

import csv
import json
import os

import numpy as np

from ndo_pin.estimation.result import Estimate

__all__ = ["estimate_columns", "write_estimate_csv", "write_estimate_parquet"]


def estimate_columns(estimate: Estimate) -> dict[str, np.ndarray]:
    """``t`` and one ``f_hat_<joint>`` column per joint [s], [N·m]."""
    table = {"t": estimate.t}
    for i, joint in enumerate(estimate.joint_names):
        table[f"f_hat_{joint}"] = estimate.f_hat[:, i]
    return table


def _header(estimate: Estimate) -> str:
    return json.dumps({"observer": estimate.observer, "settings": dict(estimate.settings)})


def write_estimate_csv(estimate: Estimate, path: str | os.PathLike) -> None:
    """Write the estimate as CSV (a comment line with the settings, a header, the rows)."""
    table = estimate_columns(estimate)
    with open(path, "w", newline="", encoding="utf-8") as stream:
        stream.write(f"# ndo_pin Estimate {_header(estimate)}\n")
        writer = csv.writer(stream)
        writer.writerow(list(table))
        for row in np.column_stack(list(table.values())).tolist():
            writer.writerow([repr(value) for value in row])


def write_estimate_parquet(estimate: Estimate, path: str | os.PathLike) -> None:
    """Write the estimate as Parquet, the settings in the metadata."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    table = pa.table({name: pa.array(v) for name, v in estimate_columns(estimate).items()})
    pq.write_table(table.replace_schema_metadata({"ndo_pin.estimate": _header(estimate)}), path)
