"""The five vendored trials of a real Panda touched by a glove-wearing person (tests/data).

Each trial holds one pose; ``label`` marks the glove's touches. ``trial(name)`` gives the log
(the Panda's link-side torque sensors as tau, joints named as the fingerless Panda's), the
glove's touch spans and Franka's own external-torque estimate on the log's time stamps.
"""

from __future__ import annotations

import gzip
import warnings
from functools import cache
from pathlib import Path
from typing import NamedTuple

import numpy as np

from ndo_pin.logs import JointLog

DATA = Path(__file__).resolve().parent / "data" / "panda_touches"
JOINTS = tuple(f"panda_joint{i}" for i in range(1, 8))
TRIALS = {"a4": 7, "b6": 6, "c2": 5, "d3": 4, "f2": 2}  # trial: the link touched (README)


class Trial(NamedTuple):
    """One trial: log (JointLog, cleaned: repeats and non-increasing stamps dropped), touches
    (n, 2) glove spans [start, end] [s] on the log's clock, link (the touched link, 1-7),
    tau_ext (N, 7) Franka's estimate [N·m] at log.t."""

    log: JointLog
    touches: np.ndarray
    link: int
    tau_ext: np.ndarray


def _spans(t: np.ndarray, label: np.ndarray) -> np.ndarray:
    edges = np.diff(np.concatenate([[0], (label > 0.5).astype(int), [0]]))
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1
    return np.column_stack([t[starts], t[ends]])


@cache
def trial(name: str) -> Trial:
    """The trial ``name`` (one of TRIALS), read once per process."""
    with gzip.open(DATA / f"{name}.csv.gz", "rt") as stream:
        header = stream.readline().strip().split(",")
        table = np.loadtxt(stream, delimiter=",")
    col = {h: i for i, h in enumerate(header)}
    t = table[:, col["time"]]

    def block(prefix: str) -> np.ndarray:
        return table[:, [col[f"{prefix}{j}"] for j in range(7)]]

    touches = _spans(t, table[:, col["label"]])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the repeats and stamps a real driver leaves
        log = JointLog.from_arrays(
            t, block("q"), block("tau_J"), dq=block("dq"), joint_names=JOINTS
        )
    first = {}
    for row, stamp in enumerate(t):
        first.setdefault(stamp, row)  # the row each kept stamp came from (stamps repeat)
    tau_ext = block("tau_ext")[[first[stamp] for stamp in log.t]]
    return Trial(log, touches, TRIALS[name], tau_ext)
