"""The comparison figure: step response, noise against settling time, paper cases, cost.

``python -m ndo_pin reproduce`` draws it with ``ndo_pin.reproduction.writers.comparison_writer``.
"""

from __future__ import annotations

from pathlib import Path

# The object API, not pyplot: no global backend or figure registry is touched, so this works
# headless (CI, ``reproduce``) and in notebooks alike.
import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import NullFormatter

from ndo_pin.comparison.study import ComparisonResult, run_comparison

__all__ = [
    "comparison_figure",
    "save_comparison_figure",
]

# Label prefix -> colour, most specific first: "NDO c=250" is not the NDO at its own gain.
COLORS = {
    "NDO c=": "C5",
    "NDO": "C3",
    "momentum": "C0",
    "DOB Q¹": "C2",
    "DOB Q²": "C1",
    "DOB decoupled": "C7",
    "SMO": "C4",
    "Kalman": "C6",
    "FDO": "C8",
}


def _color(label: str) -> str:
    for prefix, color in COLORS.items():
        if label.startswith(prefix):
            return color
    return "k"


def comparison_figure(result: ComparisonResult) -> Figure:
    """Four panels from a :class:`ComparisonResult` (panel (b) is empty without the sweep).

    (a) error after the step wrench on the Panda, noise-free; (b) settling time against the
    noise each gain of each family passes into f̂; (c) RMS error on the paper's cases; (d)
    µs per update, with one ABA call on the same model marked as the unit of ``bench``.
    """
    fig = Figure(figsize=(11.0, 8.0), layout="constrained")
    axes = fig.subplots(2, 2)
    step, pareto, paper, cost = axes.ravel()

    arm = "panda (7 DOF)"
    run = result.step_runs[arm]
    after = run.time >= run.event  # before the step the observers rest at f̂ = f_dis = 0
    for label in run.estimates:
        error = np.linalg.norm(run.error(label), axis=1)[after]
        style = "--" if label.startswith("DOB Q¹") else "-"  # it lies on the momentum curve
        step.semilogy(run.time[after], error, style, color=_color(label), label=label)
    step.set(
        xlabel="t [s]",
        ylabel="‖f̂ − f_dis‖ [N·m]",
        title=f"(a) step wrench at the tip, {arm}, no noise",
    )
    step.legend(fontsize=8)

    markers = {"arm3r": "o", "panda (7 DOF)": "s"}
    for arm_name, families in result.sweep.items():
        for family, rows in families.items():
            rows = np.array(rows)
            finite = np.isfinite(rows[:, 1])
            pareto.loglog(
                rows[finite, 1],
                rows[finite, 2],
                marker=markers[arm_name],
                color=_color(family),
                label=f"{family}, {arm_name}",
            )
    ticks = [0.02, 0.05, 0.1, 0.2, 0.5]
    pareto.set_xticks(ticks, [f"{t:g}" for t in ticks])
    pareto.xaxis.set_minor_formatter(NullFormatter())
    pareto.set(
        xlabel="5 % settling time [s] (gain grows to the left)",
        ylabel=r"$\sigma(\hat f)$ with $\sigma(\dot q)$ = 0.01 rad/s [N·m]",
        title=r"(b) gain sweep: settling time vs. noise in $\hat f$",
    )
    if result.sweep:
        pareto.legend(fontsize=7, ncol=2)

    cases = list(result.paper_rms)
    labels = list(result.paper_rms[cases[0]])
    width = 0.8 / len(labels)
    for i, label in enumerate(labels):
        values = [np.linalg.norm(result.paper_rms[case][label]) for case in cases]
        bars = paper.bar(
            np.arange(len(cases)) + i * width, values, width, color=_color(label), label=label
        )
        paper.bar_label(bars, fmt="%.2g", fontsize=6)  # the log axis has few labelled ticks
    paper.set_yscale("log")
    paper.set_xticks(np.arange(len(cases)) + 0.4 - width / 2, cases)
    paper.set(ylabel="‖RMS(f̂ − f_dis)‖ [N·m]", title="(c) paper's cases, 3R arm, after 1 s")
    paper.legend(fontsize=8)

    arms = list(result.cost)
    labels = list(result.cost[arms[0]])
    width = 0.8 / len(labels)
    for i, label in enumerate(labels):
        values = [result.cost[a][label] for a in arms]
        bars = cost.bar(
            np.arange(len(arms)) + i * width, values, width, color=_color(label), label=label
        )
        cost.bar_label(bars, fmt="%.1f", fontsize=6)
    for i, a in enumerate(arms):
        cost.hlines(
            result.aba_cost[a],
            i - width / 2,
            i + 0.8 - width / 2,
            colors="k",
            linestyles=":",
            label="one ABA call" if i == 0 else None,
        )
    cost.set_xticks(np.arange(len(arms)) + 0.4 - width / 2, arms)
    cost.set(ylabel="µs per update (Python, best batch)", title="(d) cost of one update")
    # Head room for the legend above the tallest bar and its value label.
    tallest = max(max(result.cost[a].values()) for a in arms)
    cost.set_ylim(0.0, 1.5 * tallest)
    cost.legend(fontsize=8, ncol=3, loc="upper left")
    return fig


def save_comparison_figure(
    out_dir: str | Path, result: ComparisonResult | None = None, dpi: int = 110
) -> Path:
    """Write ``observer_comparison.png`` into ``out_dir`` (created); runs the study if needed.

    Returns:
        The file's path.
    """
    result = run_comparison() if result is None else result
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    path = out / "observer_comparison.png"
    fig = comparison_figure(result)
    fig.savefig(path, dpi=dpi)
    return path
