"""The figure of an estimate: f̂ per joint over time, with the log's truth where it has one.

A simulated log's ``f_dis`` is the whole disturbance; an observer told part of it (a friction
law, an identified model) estimates only the rest, so the figure compares f̂ with
f_dis − told (``ndo_pin.estimation.truth.told_disturbance``), which still holds the payload,
the contacts and the model's error. The contacts' part alone (``f_ext``) is drawn thin when
the log has any. The legend sits above the panels, clear of the data.
"""

from __future__ import annotations

import numpy as np

# The object API, not pyplot: no global backend or figure registry (headless CI, notebooks).
from matplotlib.figure import Figure
from numpy.typing import ArrayLike

from ndo_pin.errors import InvalidInputError
from ndo_pin.estimation.result import Estimate

__all__ = ["estimate_figure"]


def _truth(estimate: Estimate, log, told) -> dict[str, np.ndarray]:
    if log is None or len(log) != len(estimate):
        return {}
    truth = {}
    if log.f_dis is not None:
        if told is None:
            truth["true f_dis (all of it)"] = log.f_dis
        else:
            told = np.asarray(told, dtype=float)
            if told.shape != log.f_dis.shape:
                raise InvalidInputError(
                    f"expected told of shape {log.f_dis.shape}, got {told.shape}"
                )
            truth["true f_dis − what the observer was told"] = log.f_dis - told
    if log.f_ext is not None and np.any(log.f_ext):
        truth["true f_ext (contacts only)"] = log.f_ext
    return truth


def estimate_figure(
    estimate: Estimate, log=None, title: str = "", *, told: ArrayLike | None = None
) -> Figure:
    """One panel per joint: f̂ [N·m] against time [s]; a simulated log's truth thin.

    Args:
        estimate: the estimate to draw.
        log: the ``JointLog`` it came from, for its ground truth (optional; same samples).
        title: the figure's title (default: the observer's name).
        told: the part of the log's f_dis the observer was told [N·m], (N, nv)
            (``told_disturbance``); f̂ is compared with f_dis − told. ``None``: the
            observer was told nothing, f̂ is compared with the whole f_dis.

    Raises:
        InvalidInputError: ``told`` of another shape than the log's f_dis.
    """
    n = len(estimate.joint_names)
    fig = Figure(figsize=(8.0, 1.6 * n + 1.1), layout="constrained")
    axes = fig.subplots(n, 1, sharex=True, squeeze=False)[:, 0]
    fig.suptitle(title or f"{estimate.observer}: estimated disturbance per joint")
    truth = _truth(estimate, log, told)
    colors = ("tab:blue", "tab:gray")
    for j, (ax, joint) in enumerate(zip(axes, estimate.joint_names, strict=True)):
        for (name, values), color in zip(truth.items(), colors, strict=False):
            ax.plot(log.t, values[:, j], linewidth=0.9, color=color, label=name)
        ax.plot(estimate.t, estimate.f_hat[:, j], linewidth=1.4, color="tab:red", label=r"$\hat f$")
        ax.set_ylabel(f"{joint}\n[N·m]", fontsize=8)
        ax.grid(alpha=0.3)
    # above the top panel, where constrained layout keeps room for it: never over the data
    axes[0].legend(
        loc="lower center", bbox_to_anchor=(0.5, 1.0), fontsize=8, ncols=3, frameon=False
    )
    axes[-1].set_xlabel("time [s]")
    return fig
