"""Figures in the style of the paper's Figs. 2–8, plus the payload sweep.

Line styles follow the paper's captions: desired or actual values thin solid, estimated or
"with NDO" values thick dashed. Each function returns a matplotlib ``Figure``;
``case_figures`` makes a case's set (``ndo_pin.reproduction`` saves them).
"""

from __future__ import annotations

from collections.abc import Sequence

# Figures are built with the object API, not pyplot: no global backend or figure registry is
# touched, so this works headless (CI) and inside notebooks alike.
import numpy as np
from matplotlib.figure import Figure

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


def _joint_axes(title: str, rows: int = 3, cols: int = 1, width: float = 7.5):
    fig = Figure(figsize=(width, 2.2 * rows + 0.6))
    axes = fig.subplots(rows, cols, sharex=True, squeeze=False)
    fig.suptitle(title)
    return fig, axes


def disturbance_figure(result: SimulationResult, title: str = "") -> Figure:
    """Fig. 2: actual (thin solid) and estimated (thick dashed) disturbance per joint."""
    fig, axes = _joint_axes(title or f"{result.scenario}: disturbance, actual vs estimated")
    for j, ax in enumerate(axes[:, 0]):
        ax.plot(result.time, result.f_dis[:, j], label="actual $f_{dis}$", **THIN)
        ax.plot(result.time, result.f_hat[:, j], label=r"estimated $\hat f_{dis}$", **THICK)
        ax.set_ylabel(f"joint {j + 1} [N·m]")
        ax.grid(alpha=0.3)
    axes[0, 0].legend(loc="upper right", fontsize=8)
    axes[-1, 0].set_xlabel("time [s]")
    fig.tight_layout()
    return fig


def joint_angles_figure(
    without: SimulationResult, with_ndo: SimulationResult, title: str = ""
) -> Figure:
    """Figs. 3 and 6: desired (thin solid) and actual (thick dashed) angles, without | with NDO."""
    fig, axes = _joint_axes(
        title or f"{with_ndo.scenario}: joint angles", rows=3, cols=2, width=11.0
    )
    for col, (result, label) in enumerate(((without, "without NDO"), (with_ndo, "with NDO"))):
        axes[0, col].set_title(label)
        for j in range(3):
            ax = axes[j, col]
            ax.plot(result.time, result.q_desired[:, j], label="desired", **THIN)
            ax.plot(result.time, result.q[:, j], label="actual", **THICK)
            ax.set_ylabel(f"$q_{j + 1}$ [rad]")
            ax.grid(alpha=0.3)
        axes[-1, col].set_xlabel("time [s]")
    axes[0, 0].legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    return fig


def control_input_figure(
    without: SimulationResult, with_ndo: SimulationResult, title: str = ""
) -> Figure:
    """Figs. 4 and 7: control input without (thin solid) and with NDO (thick dashed)."""
    fig, axes = _joint_axes(title or f"{with_ndo.scenario}: control input")
    for j, ax in enumerate(axes[:, 0]):
        ax.plot(without.time, without.tau[:, j], label="without NDO", **THIN)
        ax.plot(with_ndo.time, with_ndo.tau[:, j], label="with NDO", **THICK)
        ax.set_ylabel(rf"$\tau_{j + 1}$ [N·m]")
        ax.grid(alpha=0.3)
    axes[0, 0].legend(loc="upper right", fontsize=8)
    axes[-1, 0].set_xlabel("time [s]")
    fig.tight_layout()
    return fig


def tip_trajectory_figure(
    without: SimulationResult, with_ndo: SimulationResult, title: str = ""
) -> Figure:
    """Figs. 5 and 8: 3D tip path, desired (thin solid) and actual (thick dashed)."""
    fig = Figure(figsize=(11.5, 5.4))
    fig.suptitle(title or f"{with_ndo.scenario}: tip trajectory")
    # One box for both panels, so the two paths compare at the same scale.
    points = np.concatenate([without.tip, with_ndo.tip, with_ndo.tip_desired])
    low, high = points.min(axis=0), points.max(axis=0)
    pad = 0.05 * (high - low).max()
    for col, (result, label) in enumerate(((without, "without NDO"), (with_ndo, "with NDO"))):
        ax = fig.add_subplot(1, 2, col + 1, projection="3d")
        ax.set_xlim(low[0] - pad, high[0] + pad)
        ax.set_ylim(low[1] - pad, high[1] + pad)
        ax.set_zlim(low[2] - pad, high[2] + pad)
        ax.plot(*result.tip_desired.T, label="desired", **THIN)
        ax.plot(*result.tip.T, label="actual", **THICK)
        ax.set_title(label)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_zlabel("z [m]")
        ax.legend(loc="upper left", fontsize=8)
        ax.view_init(elev=25, azim=-60)
    fig.subplots_adjust(left=0.0, right=0.95, bottom=0.05, top=0.88, wspace=0.1)
    return fig


def tracking_error_figure(
    without: SimulationResult, with_ndo: SimulationResult, title: str = ""
) -> Figure:
    """Tracking error |q_d − q| per joint on a log scale, without and with NDO."""
    fig, axes = _joint_axes(title or f"{with_ndo.scenario}: tracking error")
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
    axes[0, 0].legend(loc="lower right", fontsize=8)
    axes[-1, 0].set_xlabel("time [s]")
    fig.tight_layout()
    return fig


def sweep_figure(rows: Sequence[SweepRow], title: str = "") -> Figure:
    """Tracking RMSE (norm over joints) versus payload, without and with NDO, and their ratio."""
    masses = [row.payload_kg for row in rows]
    fig = Figure(figsize=(11.0, 4.2))
    ax, ratio_ax = fig.subplots(1, 2)
    fig.suptitle(title or "Payload sweep (case 2: friction + payload)")
    ax.semilogy(masses, [r.rmse_without_rad for r in rows], "o-", color="0.15", label="without NDO")
    ax.semilogy(
        masses, [r.rmse_with_rad for r in rows], "s--", color="tab:red", lw=2.2, label="with NDO"
    )
    ax.set_xlabel("payload [kg]")
    ax.set_ylabel("tracking RMSE, norm over joints [rad]")
    ax.grid(alpha=0.3, which="both")
    ax.legend()
    ratio_ax.plot(masses, [r.improvement for r in rows], "o-", color="tab:blue")
    ratio_ax.axhline(5.0, color="0.4", ls=":", label="5× target")
    ratio_ax.set_xlabel("payload [kg]")
    ratio_ax.set_ylabel("RMSE without / with NDO [–]")
    ratio_ax.set_ylim(0.0, None)
    ratio_ax.grid(alpha=0.3)
    ratio_ax.legend()
    fig.tight_layout()
    return fig


def case_figures(
    title: str, without: SimulationResult, with_ndo: SimulationResult
) -> dict[str, Figure]:
    """A case's figures, keyed ``disturbance``, ``joint_angles``, ``control_input``,
    ``tip_trajectory``, ``tracking_error`` (the file names' suffixes)."""
    return {
        "disturbance": disturbance_figure(with_ndo, f"{title}: disturbance (with NDO)"),
        "joint_angles": joint_angles_figure(without, with_ndo, f"{title}: joint angles"),
        "control_input": control_input_figure(without, with_ndo, f"{title}: control input"),
        "tip_trajectory": tip_trajectory_figure(without, with_ndo, f"{title}: tip path"),
        "tracking_error": tracking_error_figure(without, with_ndo, f"{title}: tracking error"),
    }
