"""The figure of detected contacts: |f̂_j|/T_j per joint over time, the events shaded."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

# The object API, not pyplot: no global backend or figure registry (headless CI, notebooks).
from matplotlib.figure import Figure

from ndo_pin.residual.contacts import Contact

__all__ = ["contacts_figure"]


def contacts_figure(estimate: Any, contacts: Sequence[Contact], thresholds: np.ndarray) -> Figure:
    """One panel per joint: f̂_j [N·m] against t [s], ±T_j dashed, each event shaded.

    Args:
        estimate: an ``Estimate`` (``t``, ``f_hat``, ``joint_names``).
        contacts: the events of ``detect_contacts``.
        thresholds: T per joint [N·m], (nv,).
    """
    t, f_hat = np.asarray(estimate.t), np.asarray(estimate.f_hat)
    names = getattr(estimate, "joint_names", None) or [
        f"joint_{j + 1}" for j in range(f_hat.shape[1])
    ]
    fig = Figure(figsize=(8.0, 1.4 * len(names) + 0.8), layout="constrained")
    axes = fig.subplots(len(names), 1, sharex=True, squeeze=False)[:, 0]
    fig.suptitle(f"{len(contacts)} contact event(s): f̂ per joint, thresholds dashed")
    for j, (ax, name) in enumerate(zip(axes, names, strict=True)):
        ax.plot(t, f_hat[:, j], lw=0.8)
        for sign in (1.0, -1.0):
            ax.axhline(sign * thresholds[j], ls="--", lw=0.7, color="k")
        for event in contacts:
            color = "tab:red" if event.joint == j else "tab:orange"
            ax.axvspan(event.start, event.end, alpha=0.25, color=color)
        ax.set_ylabel(f"{name}\n[N·m]", fontsize=8)
    axes[-1].set_xlabel("t [s]")
    return fig
