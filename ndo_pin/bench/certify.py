"""The certificate section of ``python -m ndo_pin bench``: certify and design_gain wall times.

``certify(model, 50, dq_max=1)`` at its defaults (1024 Sobol configurations, 8 refined, every
velocity vertex) on the bundled arm, the UR5, the Panda with its fingers locked (nv = 7) and
Tiago without hands (nv = 12: prismatic torso, 7-DOF arm, 2-DOF head, two continuous wheels),
then ``design_gain`` at the noise of 50·X on the arm and the Panda.

"before" is the search ``certify`` had until commit a360216
(``ndo_pin.bench.certify_before``), timed in the same run, interleaved with today's, for
nv ≤ 7; at nv = 12 it takes about a minute, so its time there is quoted from one run on
this machine (:data:`BEFORE_S`).
Absolute times on a shared machine are noisy: quote ratios from one run.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ndo_pin import timing
from ndo_pin.bench.certify_before import threshold_before
from ndo_pin.certify import certify
from ndo_pin.gain import design_gain
from ndo_pin.models.loading import load_model
from ndo_pin.observers.gains import lower_triangular_ones

__all__ = ["BEFORE_S", "CERTIFY_MODELS", "CertifyRow", "bench_certify", "format_certify"]

CERTIFY_MODELS = ("arm3r", "ur5", "panda_arm", "tiago_no_hand")
BEFORE_S = {"tiago_no_hand": 42.5}
"""certify's wall time before [s] where it is not re-run: one run of the old search on the
idle development machine (2-core Xeon VM), as the README's benchmark says."""
RERUN_BEFORE_DOF = 7
DESIGN_MODELS = ("arm3r", "panda_arm")


class CertifyRow(NamedTuple):
    """One model's timings.

    Attributes:
        model: the load_model name.
        nv: velocity coordinates.
        certify_s: best wall time of certify [s].
        before_s: the old search's time [s]: measured in this run for nv ≤ 7, else quoted.
        design_s: wall time of design_gain at ‖50·X‖_F [s], NaN if not run.
        decay_rate: certify's rate for 50·X [1/s].
        designed_rate: the design's certified rate at the same noise [1/s], NaN if not run.
    """

    model: str
    nv: int
    certify_s: float
    before_s: float
    design_s: float
    decay_rate: float
    designed_rate: float


def bench_certify(
    models: tuple[str, ...] = CERTIFY_MODELS, repeat: int = 1, design: bool = True
) -> list[CertifyRow]:
    """Time certify (best of ``repeat``) and, for :data:`DESIGN_MODELS`, design_gain once."""
    rows = []
    for name in models:
        model = load_model(name)
        seconds, before = np.inf, BEFORE_S.get(name, float("nan"))
        if model.nv <= RERUN_BEFORE_DOF:
            before = np.inf
        for _ in range(repeat):  # interleaved: new, old, new, old, ...
            now, cert = timing.wall(lambda model=model: certify(model, 50.0, 1.0))
            seconds = min(seconds, now)
            if model.nv <= RERUN_BEFORE_DOF:
                before = min(before, timing.wall(lambda model=model: threshold_before(model))[0])
        design_s = designed = float("nan")
        if design and name in DESIGN_MODELS:
            budget = float(np.linalg.norm(50.0 * lower_triangular_ones(model.nv)))
            design_s, result = timing.wall(
                lambda model=model, budget=budget: design_gain(model, 1.0, noise=budget)
            )
            designed = result.decay_rate
        rows.append(
            CertifyRow(
                name,
                model.nv,
                seconds,
                before,
                design_s,
                cert.decay_rate,
                designed,
            )
        )
    return rows


def format_certify(rows: list[CertifyRow]) -> str:
    """A Markdown table of the rows."""
    lines = [
        "| model | nv | certify before [s] | certify now [s] | speed-up | rate of 50·X [1/s] |"
        " design_gain [s] | designed rate, same noise [1/s] |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r.model} | {r.nv} | {r.before_s:.2f} | {r.certify_s:.2f} |"
            f" {r.before_s / r.certify_s:.1f}× | {r.decay_rate:.2f} | {r.design_s:.1f} |"
            f" {r.designed_rate:.1f} |"
        )
    return "\n".join(lines)
