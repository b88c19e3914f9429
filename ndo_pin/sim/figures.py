"""Figures in the style of the paper's Figs. 2–8, plus the payload sweep.

Line styles follow the paper's captions: desired or actual values thin solid, estimated or
"with NDO" values thick dashed. Each function returns a matplotlib ``Figure``;
``case_figures`` makes a case's set (``ndo_pin.reproduction`` saves them).
"""

from __future__ import annotations

import re
from collections.abc import Sequence

# Figures are built with the object API, not pyplot: no global backend or figure registry is
# touched, so this works headless (CI) and inside notebooks alike.
import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator

from ndo_pin.sim.results import SimulationResult
from ndo_pin.sim.sweep import SweepRow

__all__ = [
    "case_figures",
    "control_input_figure",
    "disturbance_figure",
    "joint_angles_figure",
    "sweep_figure",
    "tip_trajectory_figure",
    "tracking_error_figure",
]

THIN = {"linewidth": 1.0, "linestyle": "-", "color": "0.15"}
THICK = {"linewidth": 2.2, "linestyle": "--", "color": "tab:red"}


def _nv(result: SimulationResult) -> int:
    """The run's joint count: one row of panels per joint."""
    return result.tau.shape[1]


_UNIT = re.compile(r"(\d) (kg|g|N·m|N|rad|s|ms|Hz|m|cm|mm)\b")


def _unbroken(title: str) -> str:
    """``title`` with a no-break space between each number and its unit: "2 kg" never wraps."""
    return _UNIT.sub("\\1\u00a0\\2", title)


def _joint_axes(title: str, rows: int, cols: int = 1, width: float = 7.5):
    fig = Figure(figsize=(width, 2.2 * rows + 0.9), layout="constrained")
    axes = fig.subplots(rows, cols, sharex=True, squeeze=False)
    # case 2's titles are wider than one column of panels: they wrap, but not inside "2 kg"
    fig.suptitle(_unbroken(title), wrap=True)
    return fig, axes


def _legend_above(fig: Figure, ax) -> None:
    """One legend for the figure, under the axes: never over the data or the title."""
    handles, labels = ax.get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=len(labels), fontsize=9)


def disturbance_figure(result: SimulationResult, title: str = "") -> Figure:
    """Fig. 2: actual (thin solid) and estimated (thick dashed) disturbance per joint."""
    fig, axes = _joint_axes(
        title or f"Disturbance, actual and estimated — {result.scenario}", rows=_nv(result)
    )
    for j, ax in enumerate(axes[:, 0]):
        ax.plot(result.time, result.f_dis[:, j], label="actual $f_{dis}$", **THIN)
        ax.plot(result.time, result.f_hat[:, j], label=r"estimated $\hat f_{dis}$", **THICK)
        ax.set_ylabel(f"joint {j + 1} [N·m]")
        ax.grid(alpha=0.3)
    _legend_above(fig, axes[0, 0])
    axes[-1, 0].set_xlabel("time [s]")
    return fig


def joint_angles_figure(
    without: SimulationResult, with_ndo: SimulationResult, title: str = ""
) -> Figure:
    """Figs. 3 and 6: desired (thin solid) and actual (thick dashed) angles, without | with NDO."""
    fig, axes = _joint_axes(
        title or f"Joint angles — {with_ndo.scenario}", rows=_nv(with_ndo), cols=2, width=11.0
    )
    for col, (result, label) in enumerate(((without, "without NDO"), (with_ndo, "with NDO"))):
        axes[0, col].set_title(label)
        for j in range(_nv(with_ndo)):
            ax = axes[j, col]
            ax.plot(result.time, result.q_desired[:, j], label="desired", **THIN)
            ax.plot(result.time, result.q[:, j], label="actual", **THICK)
            ax.set_ylabel(f"$q_{j + 1}$ [rad]")
            ax.grid(alpha=0.3)
        axes[-1, col].set_xlabel("time [s]")
    _legend_above(fig, axes[0, 0])
    return fig


def control_input_figure(
    without: SimulationResult, with_ndo: SimulationResult, title: str = ""
) -> Figure:
    """Figs. 4 and 7: control input without (thin solid) and with NDO (thick dashed)."""
    fig, axes = _joint_axes(title or f"Control input — {with_ndo.scenario}", rows=_nv(with_ndo))
    for j, ax in enumerate(axes[:, 0]):
        ax.plot(without.time, without.tau[:, j], label="without NDO", **THIN)
        ax.plot(with_ndo.time, with_ndo.tau[:, j], label="with NDO", **THICK)
        ax.set_ylabel(rf"$\tau_{j + 1}$ [N·m]")
        ax.grid(alpha=0.3)
    _legend_above(fig, axes[0, 0])
    axes[-1, 0].set_xlabel("time [s]")
    return fig


def tip_trajectory_figure(
    without: SimulationResult, with_ndo: SimulationResult, title: str = ""
) -> Figure:
    """Figs. 5 and 8: 3D tip path, desired (thin solid) and actual (thick dashed).

    Both panels share one cube (equal scale on x, y and z), so lengths compare across axes and
    across panels.
    """
    fig = Figure(figsize=(10.0, 5.0))
    fig.suptitle(_unbroken(title or f"Tip path — {with_ndo.scenario}"))
    points = np.concatenate([without.tip, with_ndo.tip, with_ndo.tip_desired])
    low, high = points.min(axis=0), points.max(axis=0)
    centre, half = 0.5 * (low + high), 0.55 * float((high - low).max())
    for col, (result, label) in enumerate(((without, "without NDO"), (with_ndo, "with NDO"))):
        ax = fig.add_subplot(1, 2, col + 1, projection="3d")
        ax.set_xlim(centre[0] - half, centre[0] + half)
        ax.set_ylim(centre[1] - half, centre[1] + half)
        ax.set_zlim(centre[2] - half, centre[2] + half)
        ax.set_box_aspect((1.0, 1.0, 1.0), zoom=0.95)
        # four ticks an axis: eight ran the x and y labels into each other at their corner
        for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
            axis.set_major_locator(MaxNLocator(4))
        ax.plot(*result.tip_desired.T, label="desired", **THIN)
        ax.plot(*result.tip.T, label="actual", **THICK)
        ax.set_title(label, y=0.98)
        ax.tick_params(labelsize=8, pad=1)
        ax.set_xlabel("x [m]", labelpad=8)  # clear of the tick labels at the same corner
        ax.set_ylabel("y [m]", labelpad=8)
        ax.set_zlabel("z [m]", labelpad=6)
        ax.view_init(elev=25, azim=-60)
    handles, labels = ax.get_legend_handles_labels()
    fig.legend(handles, labels, loc="upper center", bbox_to_anchor=(0.5, 0.93), ncol=2)
    fig.subplots_adjust(left=0.0, right=0.97, bottom=0.02, top=0.9, wspace=0.02)
    return fig


def tracking_error_figure(
    without: SimulationResult, with_ndo: SimulationResult, title: str = ""
) -> Figure:
    """Tracking error |q_d − q| per joint on a log scale, without and with NDO."""
    fig, axes = _joint_axes(title or f"Tracking error — {with_ndo.scenario}", rows=_nv(with_ndo))
    for j, ax in enumerate(axes[:, 0]):
        ax.semilogy(
            without.time, abs(without.tracking_error[:, j]) + 1e-9, label="without NDO", **THIN
        )
        ax.semilogy(
            with_ndo.time, abs(with_ndo.tracking_error[:, j]) + 1e-9, label="with NDO", **THICK
        )
        ax.set_ylabel(f"$|e_{j + 1}|$ [rad]")
        ax.set_ylim(1e-6, None)
        ax.grid(alpha=0.3, which="both")
    _legend_above(fig, axes[0, 0])
    axes[-1, 0].set_xlabel("time [s]")
    return fig


def sweep_figure(rows: Sequence[SweepRow], title: str = "") -> Figure:
    """Tracking RMSE (norm over joints) versus payload, without and with NDO, and their ratio."""
    masses = [row.payload_kg for row in rows]
    fig = Figure(figsize=(11.0, 4.2), layout="constrained")
    ax, ratio_ax = fig.subplots(1, 2)
    fig.suptitle(_unbroken(title or "Payload sweep of case 2 (friction + payload)"))
    ax.semilogy(masses, [r.rmse_without_rad for r in rows], "o-", color="0.15", label="without NDO")
    ax.semilogy(
        masses, [r.rmse_with_rad for r in rows], "s--", color="tab:red", lw=2.2, label="with NDO"
    )
    ax.set_xlabel("payload [kg]")
    ax.set_ylabel("tracking RMSE, norm over joints [rad]")
    ax.grid(alpha=0.3, which="both")
    ax.legend(loc="center right")  # between the two curves, clear of both
    ratio_ax.plot(masses, [r.improvement for r in rows], "o-", color="tab:blue")
    ratio_ax.set_xlabel("payload [kg]")
    ratio_ax.set_ylabel("RMSE without / with NDO [–]")
    ratio_ax.set_ylim(0.0, None)
    ratio_ax.grid(alpha=0.3)
    return fig


def case_figures(
    title: str, without: SimulationResult, with_ndo: SimulationResult
) -> dict[str, Figure]:
    """A case's figures, keyed ``disturbance``, ``joint_angles``, ``control_input``,
    ``tip_trajectory``, ``tracking_error`` (the file names' suffixes)."""
    return {
        "disturbance": disturbance_figure(
            with_ndo, f"Disturbance, actual and estimated (with NDO) — {title}"
        ),
        "joint_angles": joint_angles_figure(without, with_ndo, f"Joint angles — {title}"),
        "control_input": control_input_figure(without, with_ndo, f"Control input — {title}"),
        "tip_trajectory": tip_trajectory_figure(without, with_ndo, f"Tip path — {title}"),
        "tracking_error": tracking_error_figure(without, with_ndo, f"Tracking error — {title}"),
    }
