"""The figure of detected contacts: f̂_j per joint over time, ±T_j dashed, the events shaded.

An event is shaded red in the panel of the joint it is isolated to (the contact is on that
joint's link or beyond) and orange in the others; the legend above the panels says so.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

# The object API, not pyplot: no global backend or figure registry (headless CI, notebooks).
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from ndo_pin.residual.contacts import Contact

__all__ = ["contacts_figure"]


def contacts_figure(estimate: Any, contacts: Sequence[Contact], thresholds: np.ndarray) -> Figure:
    """One panel per joint: f̂_j [N·m] against time [s], ±T_j dashed, each event shaded.

    Args:
        estimate: an ``Estimate`` (``t``, ``f_hat``, ``joint_names``).
        contacts: the events of ``detect_contacts``.
        thresholds: T per joint [N·m], (nv,).
    """
    t, f_hat = np.asarray(estimate.t), np.asarray(estimate.f_hat)
    names = getattr(estimate, "joint_names", None) or [
        f"joint_{j + 1}" for j in range(f_hat.shape[1])
    ]
    fig = Figure(figsize=(8.0, 1.4 * len(names) + 1.3), layout="constrained")
    axes = fig.subplots(len(names), 1, sharex=True, squeeze=False)[:, 0]
    fig.suptitle(f"{len(contacts)} contact event(s): the estimate per joint and its thresholds")
    for j, (ax, name) in enumerate(zip(axes, names, strict=True)):
        ax.plot(t, f_hat[:, j], lw=0.8, color="tab:blue")
        for sign in (1.0, -1.0):
            ax.axhline(sign * thresholds[j], ls="--", lw=0.7, color="k")
        for event in contacts:
            color = "tab:red" if event.joint == j else "tab:orange"
            ax.axvspan(event.start, event.end, alpha=0.25, color=color, lw=0)
        ax.set_ylabel(f"{name}\n[N·m]", fontsize=8)
    legend = [
        Line2D([], [], lw=0.8, color="tab:blue", label=r"$\hat f_j$"),
        Line2D([], [], ls="--", lw=0.7, color="k", label=r"$\pm T_j$ (threshold)"),
        Patch(color="tab:red", alpha=0.25, label="event on this joint's link or beyond"),
        Patch(color="tab:orange", alpha=0.25, label="event isolated to another joint"),
    ]
    # above the top panel, where constrained layout keeps room for it: never over the data
    axes[0].legend(
        handles=legend,
        loc="lower center",
        bbox_to_anchor=(0.5, 1.0),
        fontsize=8,
        ncols=2,
        frameon=False,
    )
    axes[-1].set_xlabel("time [s]")
    return fig
