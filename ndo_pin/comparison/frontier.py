"""Where the paper's rule of thumb sits: certified rate against noise, designed Y against c·X.

For the bundled arm and the 7-DOF Panda, ``gain_frontier`` designs the fastest certified gain
of each shape at a few noise budgets ‖Y‖_F (``ndo_pin.design_gain``), and
``gain_comparison`` measures, on the step-wrench scenario of ``ndo_pin.comparison.study``
(white velocity noise σ = 0.01 rad/s), four observers: the paper's 50·X; the designed
symmetric Y at the same ‖Y‖_F (so the same feedthrough of white velocity noise); c·X scaled
up to the designed Y's certified rate; and the momentum observer K = k·I with k chosen to
settle as fast as the designed Y. At equal ‖Y‖_F the best c for c·X is c = 50 itself (the
rate grows with c, the budget fixes c), so that row is the paper's.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import NullFormatter

from ndo_pin.certify import certify
from ndo_pin.comparison import metrics, scenarios
from ndo_pin.comparison.arms import Arm
from ndo_pin.comparison.study import NOISE_FROM, STEP_WRENCHES, VELOCITY_NOISE
from ndo_pin.dynamics import mass_matrix
from ndo_pin.gain import GainDesign, design_gain
from ndo_pin.observers.gains import lower_triangular_ones
from ndo_pin.observers.momentum import MomentumObserver
from ndo_pin.observers.nonlinear import NonlinearDisturbanceObserver

__all__ = [
    "ComparedGain",
    "FrontierPoint",
    "frontier_figure",
    "gain_comparison",
    "gain_frontier",
]

PAPER_C = 50.0
FRONTIER_SETTINGS = {"n_samples": 32, "n_certify": 256}  # cheap enough for ``reproduce``


_DESIGNS: dict[tuple[str, float, str, float], GainDesign] = {}


def _design(arm: Arm, budget: float, shape: str, dq_max: float) -> GainDesign:
    """design_gain, remembered per (arm, budget, shape, box): the frontier and the comparison
    of ``reproduce`` share the Panda's design (about 5 s) instead of solving it twice."""
    key = (arm.name, round(budget, 9), shape, dq_max)
    if key not in _DESIGNS:
        _DESIGNS[key] = design_gain(
            arm.model, dq_max, noise=budget, shape=shape, **FRONTIER_SETTINGS
        )
    return _DESIGNS[key]


class FrontierPoint(NamedTuple):
    """One design of the frontier.

    Attributes:
        shape: "symmetric", "diagonal" or "paper".
        noise: ‖Y‖_F, the white-velocity-noise feedthrough per unit σ [N·m·s/rad].
        decay_rate: certified rate of ``certify`` [1/s].
    """

    shape: str
    noise: float
    decay_rate: float


class ComparedGain(NamedTuple):
    """One observer of :func:`gain_comparison`.

    Attributes:
        label: what it is.
        gain: Y [N·m·s/rad] for the NDO, K [1/s] for the momentum observer, (nv, nv).
        decay_rate: certified rate [1/s] (the momentum observer's error obeys ṙ = −K r, so
            its rate is λ_min(K)).
        feedthrough: ‖Y‖_F (NDO) or ‖K M(q_hold)‖_F (momentum) [N·m·s/rad].
        noise: measured max-over-joints σ of what the velocity noise adds to f̂ [N·m].
        settling: measured 5 % settling after the step wrench [s].
    """

    label: str
    gain: np.ndarray
    decay_rate: float
    feedthrough: float
    noise: float
    settling: float


def gain_frontier(
    arm: Arm,
    scales: tuple[float, ...] = (0.5, 1.0, 2.0),
    shapes: tuple[str, ...] = ("symmetric", "paper"),
    dq_max: float = 1.0,
    redesign: bool = True,
) -> list[FrontierPoint]:
    """Certified rate of the best gain of each shape at budgets scale·‖50·X‖_F.

    Args:
        arm: the robot.
        scales: budgets as multiples of ‖50·X‖_F.
        shapes: designed shapes; "paper" is closed form (c = 50·scale: the budget fixes c).
        dq_max: velocity box [rad/s].
        redesign: solve the SDP at every budget; False designs once at the first scale and
            certifies its multiples (a lower bound of the frontier, cheaper: ``reproduce``
            uses it for the Panda).
    """
    nv = arm.model.nv
    reference = float(np.linalg.norm(PAPER_C * lower_triangular_ones(nv)))
    points = []
    for shape in shapes:
        base = None
        for scale in scales:
            budget = scale * reference
            if shape == "paper":
                rate = certify(arm.model, gain=PAPER_C * scale, dq_max=dq_max).decay_rate
            elif redesign or base is None:
                base = _design(arm, budget, shape, dq_max)
                base_scale, rate = scale, base.decay_rate
            else:
                multiple = np.array(base.gain) * (scale / base_scale)
                rate = certify(arm.model, gain=multiple, dq_max=dq_max).decay_rate
            points.append(FrontierPoint(shape, budget, float(rate)))
    return points


def gain_comparison(arm: Arm, dq_max: float = 1.0, duration: float = 0.8) -> list[ComparedGain]:
    """The four observers of the module docstring, measured on one step-wrench scenario."""
    model, nv = arm.model, arm.model.nv
    x = lower_triangular_ones(nv)
    paper = PAPER_C * x
    budget = float(np.linalg.norm(paper))
    design = _design(arm, budget, "symmetric", dq_max)
    paper_rate = certify(model, gain=PAPER_C, dq_max=dq_max).decay_rate
    # c·X's rate is nearly affine in c beyond its threshold: secant steps on c, then the
    # smallest c tried whose certified rate reaches the design's.
    target, tried = design.decay_rate, {PAPER_C: paper_rate}
    c_old, c = PAPER_C, PAPER_C * target / max(paper_rate, 1e-9)
    for _ in range(6):
        tried[c] = certify(model, gain=c, dq_max=dq_max).decay_rate
        if abs(tried[c] - target) <= 2e-3 * target and tried[c] >= target:
            break
        slope = (tried[c] - tried[c_old]) / (c - c_old)
        c_old, c = c, c + (1.001 * target - tried[c]) / slope
    high = min((c for c, rate in tried.items() if rate >= target), default=c)
    matched = high * x
    gains = {
        f"paper {PAPER_C:g}·X": paper,
        "designed Y, same ‖Y‖_F": np.array(design.gain),
        f"{high:.0f}·X, designed Y's rate": matched,
    }
    wrench = np.array(STEP_WRENCHES[arm.name])
    makers = {k: (lambda m, g=g: NonlinearDisturbanceObserver(m, gain=g)) for k, g in gains.items()}
    only = {"designed": makers["designed Y, same ‖Y‖_F"]}
    designed_settling = metrics.settling_time(
        scenarios.step_wrench(arm, wrench, only, 0.1, duration), "designed"
    )
    k = math.log(20.0) / designed_settling  # a first-order residual settles in ln(20)/k
    makers["momentum, same settling"] = lambda m: MomentumObserver(m, gain=k)
    clean = scenarios.step_wrench(arm, wrench, makers, 0.1, duration)
    noisy = scenarios.step_wrench(arm, wrench, makers, 0.1, duration, VELOCITY_NOISE, seed=1)
    m_hold = mass_matrix(model, clean.q[0])
    rates = {
        f"paper {PAPER_C:g}·X": paper_rate,
        "designed Y, same ‖Y‖_F": design.decay_rate,
        f"{high:.0f}·X, designed Y's rate": tried.get(high, target),
        "momentum, same settling": k,
    }
    gains["momentum, same settling"] = k * np.eye(nv)
    rows = []
    for label, gain in gains.items():
        momentum = label.startswith("momentum")
        rows.append(
            ComparedGain(
                label=label,
                gain=gain,
                decay_rate=float(rates[label]),
                feedthrough=float(np.linalg.norm(gain @ m_hold if momentum else gain)),
                noise=float(metrics.noise_amplification(noisy, clean, label, NOISE_FROM).max()),
                settling=metrics.settling_time(clean, label),
            )
        )
    return rows


def frontier_figure(
    frontiers: dict[str, list[FrontierPoint]], compared: dict[str, list[ComparedGain]]
) -> Figure:
    """Certified rate against ‖Y‖_F per arm: one line per shape, the compared gains marked."""
    fig = Figure(figsize=(10.0, 4.2), layout="constrained")
    axes = fig.subplots(1, len(frontiers), squeeze=False)[0]
    styles = {"symmetric": ("C0", "o-"), "diagonal": ("C2", "s-"), "paper": ("C3", "^--")}
    names = {
        "symmetric": "designed symmetric Y",
        "diagonal": "designed diagonal Y",
        "paper": "paper's shape c·X",
    }
    for ax, (arm, points) in zip(axes, frontiers.items(), strict=True):
        for shape in dict.fromkeys(p.shape for p in points):
            line = sorted((p.noise, p.decay_rate) for p in points if p.shape == shape)
            color, style = styles[shape]
            ax.plot(*zip(*line, strict=True), style, color=color, label=names[shape])
        values = sorted([p.noise for p in points] + [r.feedthrough for r in compared.get(arm, [])])
        middle = math.sqrt(values[0] * values[-1])  # the log axis's centre
        for i, row in enumerate(compared.get(arm, [])):
            ax.plot(row.feedthrough, row.decay_rate, "k*", markersize=9)
            # Labels in the right half run leftwards and sit above their star, clear of the
            # labels of the left half at the same height.
            right = row.feedthrough > middle
            ax.annotate(
                # mathtext: the font draws a combining hat (f̂) as a bare f
                f"{row.label}\n{row.decay_rate:.1f} 1/s, $\\sigma(\\hat f)$ {row.noise:.2f} N·m",
                (row.feedthrough, row.decay_rate),
                textcoords="offset points",
                xytext=(-6, 8) if right else (6, (-4, -14, -4, 6)[i % 4]),
                ha="right" if right else "left",
                fontsize=7,
            )
        ax.set_xscale("log")
        ax.set_yscale("log")
        ticks = [v for i, v in enumerate(values) if i == 0 or v > 1.1 * values[i - 1]]
        ticks = [round(t) for t in ticks]
        ax.set_xticks(ticks, [f"{t:g}" for t in ticks], fontsize=7)
        ax.xaxis.set_minor_formatter(NullFormatter())
        ax.set_yticks([2, 5, 10, 20, 50], ["2", "5", "10", "20", "50"])
        ax.yaxis.set_minor_formatter(NullFormatter())
        ax.set_xlabel("noise feedthrough ‖Y‖_F (momentum: ‖K·M‖_F) [N·m·s/rad]")
        ax.set_ylabel("certified decay rate [1/s]")
        ax.set_title(f"{arm}, |q̇ᵢ| ≤ 1 rad/s")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8, loc="lower right")
    return fig
