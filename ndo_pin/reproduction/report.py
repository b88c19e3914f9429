"""What ``reproduce`` reports: the content of metrics.json and the printed table."""

from __future__ import annotations

from collections.abc import Iterable, Mapping

from ndo_pin.reproduction.cases import CaseResult
from ndo_pin.sim.sweep import SweepRow

__all__ = ["format_table", "metrics_document"]


def metrics_document(cases: Mapping[str, CaseResult], sweep: Iterable[SweepRow]) -> dict:
    """The content of metrics.json.

    ``{"cases": {name: C}, "payload_sweep": [row, ...], "settings": {...}}`` with
    C = ``{"title", "without_ndo": {...}, "with_ndo": {...}, "disturbance_rms": [...],
    "improvement": [...]}`` (per-joint lists, ``RunMetrics.to_dict``) and each row
    ``SweepRow.to_dict``.
    """
    document: dict = {"cases": {}, "payload_sweep": [row.to_dict() for row in sweep]}
    for name, case in cases.items():
        document["cases"][name] = {
            "title": case.scenario.title,
            "without_ndo": case.metrics_without.to_dict(),
            "with_ndo": case.metrics_with.to_dict(),
            # The true disturbance of the run in which it is estimated and compensated.
            "disturbance_rms": list(case.metrics_with.disturbance_rms),
            "improvement": list(case.improvement),
        }
    any_case = next(iter(cases.values()), None)
    if any_case is not None:
        s = any_case.scenario
        document["settings"] = {
            "robot": s.robot,
            "gain_c": s.gain,
            "kp_per_s2": s.kp,
            "kd_per_s": s.kd,
            "dt_s": s.dt,
            "duration_s": any_case.duration,
            "transient_s": s.transient,
            "observer": any_case.with_ndo.observer,
        }
    return document


def format_table(cases: Mapping[str, CaseResult], sweep: Iterable[SweepRow]) -> str:
    """A plain-text table of the tracking RMSE per joint and the sweep (the README's)."""

    def joints(values: Iterable[float], fmt: str = "{:9.2e}") -> str:
        return " ".join(fmt.format(v) for v in values)

    lines = [
        f"{'case':18} {'run':12} {'tracking RMSE per joint [rad]':>31} {'est. RMSE [N·m]':>28}",
    ]
    for name, case in cases.items():
        lines.append(
            f"{name:18} {'without NDO':12} {joints(case.metrics_without.tracking_rmse_rad):>31}"
        )
        lines.append(
            f"{'':18} {'with NDO':12} {joints(case.metrics_with.tracking_rmse_rad):>31}"
            f" {joints(case.metrics_with.estimation_rmse, '{:9.3f}'):>28}"
        )
        lines.append(f"{'':18} {'improvement':12} {joints(case.improvement, '{:8.1f}x'):>31}")
    lines.append("")
    lines.append(
        f"{'payload [kg]':>12} {'RMSE without':>13} {'RMSE with':>11} {'ratio':>7}"
        "   (norm over joints, rad)"
    )
    for row in sweep:
        lines.append(
            f"{row.payload_kg:12.1f} {row.rmse_without_rad:13.2e} {row.rmse_with_rad:11.2e}"
            f" {row.improvement:6.1f}x"
        )
    return "\n".join(lines)
