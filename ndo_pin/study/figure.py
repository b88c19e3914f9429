"""The figure of a study: how the observers' measures are distributed over the samples."""

from __future__ import annotations

import numpy as np
import pyarrow as pa
from matplotlib.figure import Figure
from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

from ndo_pin.study.spec import StudySpec

__all__ = ["study_figure"]


def study_figure(table: pa.Table, spec: StudySpec) -> Figure:
    """Four panels: tracking gain and relative estimation error per observer (histograms),
    tracking gain against the drawn model error, and settling time against noise σ."""
    rows = table.to_pylist()
    labels = [o.label for o in spec.observers]
    # A bare Figure, as sim.figures': no pyplot state to leak, no backend switched on import.
    fig = Figure(figsize=(10, 7), layout="constrained")
    axes = fig.subplots(2, 2)
    gains, estimation, error, settling, noise = axes[0, 0], axes[0, 1], axes[1, 0], axes[1, 1], {}
    for label in labels:
        mine = [r for r in rows if r["observer"] == label]
        gain = np.array([r["improvement"] for r in mine], float)
        finite = gain[np.isfinite(gain) & (gain > 0)]
        bins = np.geomspace(max(finite.min(), 0.1), finite.max() * 1.01, 25) if finite.size else 10
        gains.hist(finite, bins=bins, histtype="step", linewidth=1.5, label=label)
        estimation.hist([r["estimation_relative"] for r in mine], bins=25, histtype="step",
                        linewidth=1.5, label=label)  # fmt: skip
        error.scatter([r["model_error"] for r in mine], gain, s=8, alpha=0.6, label=label)
        noise[label] = ([r["velocity_noise"] for r in mine], [r["settling_s"] for r in mine])
        settling.scatter(*noise[label], s=8, alpha=0.6, label=label)
    gains.set_xscale("log")
    gains.axvline(spec.improvement_target, color="k", linestyle="--", linewidth=1)
    gains.set(xlabel="tracking RMSE without / with compensation [–]", ylabel="samples")
    estimation.set(xlabel="estimation RMSE / RMS of f_dis [–]", ylabel="samples")
    error.set_yscale("log")
    error.axhline(spec.improvement_target, color="k", linestyle="--", linewidth=1)
    error.set(xlabel="largest drawn model error |u| [–]", ylabel="tracking gain [–]")
    settling.set(xlabel="velocity noise σ [rad/s]", ylabel="settling to 20 % [s]")
    plain = FuncFormatter(lambda value, _: f"{value:g}")
    for axis in (gains.xaxis, error.yaxis):  # 5, 10, 20, 50 rather than 5×10⁰ …
        axis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
        axis.set_major_formatter(plain)
        axis.set_minor_formatter(NullFormatter())
    for ax in axes.flat:
        ax.grid(True, alpha=0.3)
    gains.legend(fontsize=8)
    samples = len({r["sample"] for r in rows})
    fig.suptitle(f"{spec.name}: {samples} samples, model error ±{spec.model_error:.0%}")
    return fig
