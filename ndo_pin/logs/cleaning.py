"""Cleaning a log's rows: what real drivers write that an observer must not see.

Seen in real arm logs: a truncated last row, one time stamp of −2.7e154 among stamps near
1.7e9 s, samples published twice, jitter of several ms around the period. The rules, in
this order (each row is counted once, under the first rule it breaks):

``non_finite``      a NaN or inf in any value (position, velocity, torque, ground truth).
``absurd_stamp``    a non-finite stamp, or one farther from the median stamp than
                    ``ABSURD_SPANS`` times the log's nominal span N·d (d the median positive
                    step) plus 1 s: garbage, not a pause in the recording.
``non_increasing``  a stamp not after the previous kept one. A lone stamp that jumps ahead
                    of both neighbours (t_k > t_k+1 > t_k−1) is dropped itself, so one bad
                    stamp does not take every later row with it.
``repeated``        every value identical to the previous kept row: the driver published
                    the same sample again (a real encoder and current sensor never repeat
                    to the last bit while the arm moves; at rest this drops true repeats,
                    which leaves the estimate unchanged because the held state is the same).

Dropped rows are counted in a :class:`CleaningReport` and announced by a
:class:`LogCleaningWarning`, never silently. Nothing is resampled: the kept
rows keep their own stamps, so dt varies per sample.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, fields

import numpy as np

from ndo_pin.errors import LogError, NdoWarning

__all__ = ["ABSURD_SPANS", "CleaningReport", "LogCleaningWarning", "clean_rows"]

ABSURD_SPANS = 1000.0


class LogCleaningWarning(NdoWarning):
    """Rows of a log were dropped (NaN, absurd or out-of-order stamp, repeated, malformed)."""


@dataclass(frozen=True)
class CleaningReport:
    """How many rows were dropped, and why (module docstring).

    Attributes:
        rows_read: rows in the source, including the dropped ones.
        malformed: rows a reader could not parse (missing fields, text for a number).
        non_finite: rows with a NaN or inf value.
        absurd_stamp: rows with a stamp that cannot belong to the log.
        non_increasing: rows whose stamp is not after the previous kept one.
        repeated: rows identical to the previous kept one.
    """

    rows_read: int = 0
    malformed: int = 0
    non_finite: int = 0
    absurd_stamp: int = 0
    non_increasing: int = 0
    repeated: int = 0

    @property
    def dropped(self) -> int:
        """Rows dropped for any reason."""
        return self.rows_read - self.rows_kept

    @property
    def rows_kept(self) -> int:
        """Rows left in the log."""
        counts = (self.malformed, self.non_finite, self.absurd_stamp)
        return self.rows_read - sum(counts) - self.non_increasing - self.repeated

    def after(self, earlier: CleaningReport) -> CleaningReport:
        """This report on rows that an ``earlier`` cleaning already kept: the counts add up."""
        if not earlier.rows_read:
            return self
        counts = {f.name: getattr(self, f.name) + getattr(earlier, f.name) for f in fields(self)}
        counts["rows_read"] = earlier.rows_read
        return CleaningReport(**counts)

    def summary(self) -> str:
        """One line: the counts that are not zero."""
        parts = [
            f"{getattr(self, f.name)} {f.name.replace('_', ' ')}"
            for f in fields(self)[1:]
            if getattr(self, f.name)
        ]
        return f"dropped {self.dropped} of {self.rows_read} rows ({', '.join(parts) or 'none'})"


def _absurd(t: np.ndarray) -> np.ndarray:
    finite = np.isfinite(t)
    if finite.sum() < 2:
        return ~finite
    stamps = t[finite]
    steps = np.diff(stamps)
    positive = steps[steps > 0]
    period = float(np.median(positive)) if positive.size else 0.0
    limit = ABSURD_SPANS * len(t) * period + 1.0
    with np.errstate(invalid="ignore"):
        return ~finite | (np.abs(t - np.median(stamps)) > limit)


def _increasing(t: np.ndarray) -> np.ndarray:
    keep = np.ones(len(t), bool)
    if len(t) > 2:  # a lone spike ahead of both neighbours goes, not everything after it
        spike = (t[1:-1] > t[2:]) & (t[2:] > t[:-2])
        keep[1:-1] &= ~spike
    kept = np.flatnonzero(keep)
    stamps = t[kept]
    running = np.maximum.accumulate(stamps)
    ok = np.ones(len(kept), bool)
    ok[1:] = stamps[1:] > running[:-1]
    keep[kept[~ok]] = False
    return keep


def clean_rows(
    t: np.ndarray,
    values: list[np.ndarray],
    *,
    measured: int | None = None,
    source: str = "arrays",
    malformed: int = 0,
    strict: bool = False,
    first_row: int = 0,
) -> tuple[np.ndarray, CleaningReport]:
    """Which rows to keep, and the report of the others.

    Args:
        t: stamps, (N,), in any unit (float or integer).
        values: the per-row arrays (N, k) (or (N,)) to check for NaN and repeats.
        measured: how many of ``values`` (the first ones) are measurements, compared for
            repeats; the rest (ground truth) only checked for NaN. All if omitted.
        source: the file or "arrays", for the messages.
        malformed: rows the reader already dropped, added to the report.
        strict: raise on the first row that would be dropped instead of dropping it.
        first_row: the number of the first row in the source, for the messages.

    Returns:
        A boolean mask (N,) of the rows to keep and the report. A warning is issued when
        anything was dropped.

    Raises:
        LogError: ``strict`` and a bad row (the message names the row and the rule), or
            fewer than one row left.
    """
    n = len(t)
    if not n:
        raise LogError(f"{source}: expected at least one row, got none ({malformed} malformed)")
    blocks = [np.asarray(v).reshape(n, -1) for v in values]
    counts = {}
    keep = np.ones(n, bool)
    finite = np.all([np.all(np.isfinite(b), axis=1) for b in blocks], axis=0)
    rules = (
        ("non_finite", lambda idx: ~finite[idx]),
        ("absurd_stamp", lambda idx: _absurd(t[idx])),
        ("non_increasing", lambda idx: ~_increasing(t[idx])),
        ("repeated", lambda idx: _repeats(blocks[:measured], idx)),
    )
    for name, rule in rules:
        index = np.flatnonzero(keep)
        bad = index[rule(index)] if index.size else index
        if strict and bad.size:
            raise LogError(
                f"{source}: sample {first_row + int(bad[0])} (counted from 0) is"
                f" {name.replace('_', ' ')}; clean=True (--clean) drops such rows"
            )
        keep[bad] = False
        counts[name] = int(bad.size)
    report = CleaningReport(rows_read=n + malformed, malformed=malformed, **counts)
    if not keep.any():
        raise LogError(f"{source}: no usable rows ({report.summary()})")
    if report.dropped:
        warnings.warn(f"{source}: {report.summary()}", LogCleaningWarning, stacklevel=4)
    return keep, report


def _repeats(blocks: list[np.ndarray], index: np.ndarray) -> np.ndarray:
    same = np.zeros(len(index), bool)
    if len(index) > 1:
        rows = np.concatenate([b[index] for b in blocks], axis=1)
        same[1:] = np.all(rows[1:] == rows[:-1], axis=1)
    return same
