"""The figure of an estimate: f̂ per joint over time, with the log's truth where it has one.

A simulated log's ``f_dis`` is the whole disturbance; an observer told part of it (a friction
law, an identified model) estimates only the rest, so the figure compares f̂ with
f_dis − told (``ndo_pin.estimation.truth.told_disturbance``), which still holds the payload,
the contacts and the model's error. The contacts' part alone (``f_ext``) is drawn thin when
the log has any. Detected contacts (``detect_contacts``' events) are shaded over their span
on every panel; where the truth is known (a simulated log's f_ext, the pushes a live
simulation was given) a green bar at each panel's foot marks each true contact's span. The
legend sits above the panels, clear of the data.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

# The object API, not pyplot: no global backend or figure registry (headless CI, notebooks).
from matplotlib.figure import Figure
from numpy.typing import ArrayLike

from ndo_pin.errors import InvalidInputError
from ndo_pin.estimation.result import Estimate

__all__ = ["estimate_figure", "true_spans"]

_DETECTED = dict(color="tab:red", alpha=0.13, linewidth=0)
_TRUE = dict(ymin=0.0, ymax=0.07, color="tab:green", alpha=0.7, linewidth=0)


def true_spans(log) -> list[tuple[float, float]]:
    """[start, end] [s] of each span where a log's true f_ext is not zero (none without)."""
    if log is None or log.f_ext is None:
        return []
    on = np.concatenate([[False], np.any(log.f_ext != 0.0, axis=1), [False]])
    edges = np.flatnonzero(np.diff(on.astype(np.int8)))
    starts, ends = edges[::2], edges[1::2]  # every rise has its fall: on ends False
    return [(float(log.t[a]), float(log.t[b - 1])) for a, b in zip(starts, ends, strict=True)]


def _spans(value: object, name: str) -> list[tuple[float, float]]:
    try:
        spans = [(float(a), float(b)) for a, b in value]
    except (TypeError, ValueError):
        raise InvalidInputError(
            f"expected {name} as (start, end) pairs [s], got {value!r:.80}"
        ) from None
    return spans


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
    estimate: Estimate,
    log=None,
    title: str = "",
    *,
    told: ArrayLike | None = None,
    contacts: Sequence = (),
    truth: Sequence[tuple[float, float]] | None = None,
) -> Figure:
    """One panel per joint: f̂ [N·m] against time [s]; a simulated log's truth thin.

    Args:
        estimate: the estimate to draw.
        log: the ``JointLog`` it came from, for its ground truth (optional; same samples).
        title: the figure's title (default: the observer's name).
        told: the part of the log's f_dis the observer was told [N·m], (N, nv)
            (``told_disturbance``); f̂ is compared with f_dis − told. ``None``: the
            observer was told nothing, f̂ is compared with the whole f_dis.
        contacts: detected events (anything with ``start`` and ``end`` [s], e.g.
            ``Contact``), shaded over their span.
        truth: the true contacts' spans, (start, end) [s] each, marked at each panel's
            foot; ``None``: the spans where the log's f_ext is not zero (``true_spans``).

    Raises:
        InvalidInputError: ``told`` of another shape than the log's f_dis; ``contacts``
            without start and end; ``truth`` not (start, end) pairs.
    """
    n = len(estimate.joint_names)
    fig = Figure(figsize=(8.0, 1.6 * n + 1.1), layout="constrained")
    axes = fig.subplots(n, 1, sharex=True, squeeze=False)[:, 0]
    fig.suptitle(title or f"{estimate.observer}: estimated disturbance per joint")
    lines = _truth(estimate, log, told)
    try:
        detected = [(float(c.start), float(c.end)) for c in contacts]
    except (AttributeError, TypeError, ValueError):
        raise InvalidInputError(
            f"expected contacts as events with start and end [s], got {contacts!r:.80}"
        ) from None
    known = true_spans(log) if truth is None else _spans(truth, "truth")
    colors = ("tab:blue", "tab:gray")
    # the least y range of a panel [N·m]: 2 % of the largest |f̂| of any joint, 0.1 at least
    least = max(0.1, 0.02 * float(np.abs(estimate.f_hat).max(initial=0.0)))
    for j, (ax, joint) in enumerate(zip(axes, estimate.joint_names, strict=True)):
        for k, (start, end) in enumerate(detected):
            ax.axvspan(start, end, **_DETECTED, label="detected contact" if k == 0 else None)
        for k, (start, end) in enumerate(known):
            ax.axvspan(start, end, **_TRUE, label="true contact" if k == 0 else None)
        for (name, values), color in zip(lines.items(), colors, strict=False):
            ax.plot(log.t, values[:, j], linewidth=0.9, color=color, label=name)
        ax.plot(estimate.t, estimate.f_hat[:, j], linewidth=1.4, color="tab:red", label=r"$\hat f$")
        ax.set_ylabel(f"{joint}\n[N·m]", fontsize=8)
        ax.grid(alpha=0.3)
        low, high = ax.get_ylim()
        if high - low < least:  # a joint that sees nothing: not its rounding noise magnified
            middle = 0.5 * (low + high)
            ax.set_ylim(middle - 0.5 * least, middle + 0.5 * least)
    # above the top panel, where constrained layout keeps room for it: never over the data;
    # the curves first, the spans after them
    handles, labels = axes[0].get_legend_handles_labels()
    order = sorted(range(len(labels)), key=lambda i: labels[i].endswith(" contact"))
    axes[0].legend(
        [handles[i] for i in order], [labels[i] for i in order], loc="lower center",
        bbox_to_anchor=(0.5, 1.0), fontsize=8, ncols=3, frameon=False,
    )  # fmt: skip
    axes[-1].set_xlabel("time [s]")
    return fig
