"""The figure of an estimate: f̂ per joint over time, with the log's truth where it has one."""

from __future__ import annotations

# The object API, not pyplot: no global backend or figure registry (headless CI, notebooks).
from matplotlib.figure import Figure

from ndo_pin.estimation.result import Estimate

__all__ = ["estimate_figure"]


def estimate_figure(estimate: Estimate, log=None, title: str = "") -> Figure:
    """One panel per joint: f̂ [N·m] against t [s]; f_dis and f_ext of a simulated log thin.

    Args:
        estimate: the estimate to draw.
        log: the ``JointLog`` it came from, for its ground truth (optional; same samples).
        title: the figure's title (default: the observer's name).
    """
    n = len(estimate.joint_names)
    fig = Figure(figsize=(8.0, 1.6 * n + 0.8), layout="constrained")
    axes = fig.subplots(n, 1, sharex=True, squeeze=False)[:, 0]
    fig.suptitle(title or f"{estimate.observer}: estimated disturbance per joint")
    truth = {}
    if log is not None and len(log) == len(estimate):
        truth = {name: getattr(log, name) for name in ("f_dis", "f_ext")}
    for j, (ax, joint) in enumerate(zip(axes, estimate.joint_names, strict=True)):
        for name, values in truth.items():
            if values is not None:
                ax.plot(log.t, values[:, j], linewidth=0.9, label=f"true {name}")
        ax.plot(estimate.t, estimate.f_hat[:, j], linewidth=1.6, color="tab:red", label=r"$\hat f$")
        ax.set_ylabel(f"{joint}\n[N·m]", fontsize=8)
        ax.grid(alpha=0.3)
    axes[0].legend(loc="upper right", fontsize=8, ncols=3)
    axes[-1].set_xlabel("time [s]")
    return fig
