"""What the comparison says, as ratios computed from a :class:`ComparisonResult`.

Notebook 03, its tests and the README's "which observer to pick" all read these numbers, so
the prose cannot drift from the measurements: :func:`recommendation` writes the advice from
them, choosing its words ("lower", "higher") by the sign of each comparison.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from ndo_pin.comparison.metrics import noise_at_settling
from ndo_pin.comparison.study import NDO_GAIN, NDO_MATCHED_GAIN, ComparisonResult
from ndo_pin.comparison.tracking import NONE, TrackingComparison

__all__ = ["Findings", "findings", "recommendation", "tracking_claim"]

NDO, MOMENTUM, DOB1, DOB2 = "NDO c·X", "momentum K=45", "DOB Q¹ ω=45", "DOB Q² ω=45"
DECOUPLED, MATCHED = "DOB decoupled", f"NDO c={NDO_MATCHED_GAIN:g}"


@dataclass(frozen=True)
class Findings:
    """The comparison's claims as numbers. Ratios are NDO / other unless named otherwise.

    Attributes:
        decoupled_vs_ndo: case -> ‖RMS error‖ of the decoupled DOB / that of the NDO (c = 50).
        ndo_vs_momentum: case -> ‖RMS error‖ of the NDO at c = 50 / momentum at K = 45.
        matched_vs_momentum: case -> the same for the speed-matched NDO (c = 250).
        ndo_settling: arm -> 5 % step settling time of the NDO at its gain [s].
        momentum_settling: arm -> the same for the momentum observer at K = 45 [s].
        noise_vs_momentum: arm -> noise of the NDO at its gain / the momentum family's noise
            interpolated at the same settling time (``metrics.noise_at_settling``).
        noise_vs_dob2: arm -> the same against the DOB Q² family.
        momentum_dob1_gap: largest relative difference between momentum K=45 and DOB Q¹ ω=45
            over the paper cases' RMS norms, the settling times and the noise σ [–].
        cost_vs_momentum: arm -> µs per update of the NDO / of the momentum observer.
        cost_vs_dob1: arm -> µs per update of the NDO / of DOB Q¹.
        cost_in_aba: arm -> µs per update of the NDO / one ABA call.
        slowest_update: the largest µs per update of any observer on any arm [µs].
    """

    decoupled_vs_ndo: Mapping[str, float]
    ndo_vs_momentum: Mapping[str, float]
    matched_vs_momentum: Mapping[str, float]
    ndo_settling: Mapping[str, float]
    momentum_settling: Mapping[str, float]
    noise_vs_momentum: Mapping[str, float]
    noise_vs_dob2: Mapping[str, float]
    momentum_dob1_gap: float
    cost_vs_momentum: Mapping[str, float]
    cost_vs_dob1: Mapping[str, float]
    cost_in_aba: Mapping[str, float]
    slowest_update: float


def _norm(result: ComparisonResult, case: str, label: str) -> float:
    return float(np.linalg.norm(result.paper_rms[case][label]))


def _relative(a: float, b: float) -> float:
    return abs(a - b) / max(abs(a), abs(b))


def findings(result: ComparisonResult) -> Findings:
    """The ratios of :class:`Findings`; the noise ratios need the gain sweep (else ``nan``)."""
    cases, arms = list(result.paper_rms), list(result.settling)

    def per_case(numerator: str, denominator: str) -> dict[str, float]:
        return {c: _norm(result, c, numerator) / _norm(result, c, denominator) for c in cases}

    def noise_ratio(family: str) -> dict[str, float]:
        ratios = {}
        for arm in arms:
            rows = result.sweep.get(arm, {}).get(family, ())
            other = noise_at_settling(rows, result.settling[arm][NDO])
            ratios[arm] = result.noise[arm][NDO] / other
        return ratios

    gaps = [_relative(_norm(result, c, MOMENTUM), _norm(result, c, DOB1)) for c in cases]
    for arm in arms:
        gaps.append(_relative(result.settling[arm][MOMENTUM], result.settling[arm][DOB1]))
        gaps.append(_relative(result.noise[arm][MOMENTUM], result.noise[arm][DOB1]))

    def cost(other: str) -> dict[str, float]:
        return {arm: result.cost[arm][NDO] / result.cost[arm][other] for arm in arms}

    return Findings(
        decoupled_vs_ndo=per_case(DECOUPLED, NDO),
        ndo_vs_momentum=per_case(NDO, MOMENTUM),
        matched_vs_momentum=per_case(MATCHED, MOMENTUM),
        ndo_settling={arm: result.settling[arm][NDO] for arm in arms},
        momentum_settling={arm: result.settling[arm][MOMENTUM] for arm in arms},
        noise_vs_momentum=noise_ratio("momentum"),
        noise_vs_dob2=noise_ratio("DOB Q²"),
        momentum_dob1_gap=float(max(gaps)),
        cost_vs_momentum=cost(MOMENTUM),
        cost_vs_dob1=cost(DOB1),
        cost_in_aba={arm: result.cost[arm][NDO] / result.aba_cost[arm] for arm in arms},
        slowest_update=max(max(costs.values()) for costs in result.cost.values()),
    )


def _span(values: Mapping[str, float]) -> str:
    low, high = min(values.values()), max(values.values())
    return f"{low:.1f}×" if round(low, 1) == round(high, 1) else f"{low:.1f}–{high:.1f}×"


def _than(values: Mapping[str, float]) -> str:
    """'1.8–2.1× lower' / '1.5× higher' for ratios NDO / other, worded by their sign."""
    ratios = list(values.values())
    if all(r < 1.0 for r in ratios):
        return _span({k: 1.0 / r for k, r in values.items()}) + " lower"
    if all(r > 1.0 for r in ratios):
        return _span(values) + " higher"
    return _span(values) + " as large (lower in some cases, higher in others)"


def _seconds(values: Mapping[str, float]) -> str:
    return " and ".join(f"{t:.3f} s" for t in values.values())


def tracking_claim(tracking: TrackingComparison) -> str:
    """What closed-loop tracking says about the paper's claim against linear DOBs (Markdown),
    worded by the signs of the measured ratios."""
    vs_ndo = tracking.ratio(DECOUPLED, NDO)
    vs_none = tracking.ratio(DECOUPLED, NONE)
    dob1, dob2 = tracking.ratio(NDO, DOB1), tracking.ratio(NDO, DOB2)
    worse_than_none = all(r > 1.0 for r in vs_none.values())
    return (
        "- **The paper's claim, in closed loop** (computed torque with each observer's estimate"
        f" subtracted, both cases, {tracking.duration:g} s): with the decoupled DOB compensating"
        f" the tracking error is {_span(vs_ndo)} the NDO's"
        + (
            f" and {_span(vs_none)} that of no compensation at all: its estimate re-adds the"
            " gravity and coupling the computed torque already cancels."
            if worse_than_none
            else f"; against no compensation it is {_span(vs_none)}."
        )
        + " So the claim holds against that DOB, which this controller is not built for."
        " Against a linear DOB on the same rigid-body model it does not hold as a rule: the"
        f" NDO at c = 50 has a tracking error {_than(dob1)} than DOB Q¹'s (the momentum"
        f" observer's) and {_than(dob2)} than DOB Q²'s."
    )


def recommendation(found: Findings, tracking: TrackingComparison | None = None) -> str:
    """Which observer to pick when, written from the numbers (a Markdown bullet list).

    Args:
        found: the estimation measures.
        tracking: closed-loop tracking with each observer compensating; adds the bullet on
            the paper's claim (:func:`tracking_claim`) when given.
    """
    c_arm = " and ".join(f"c = {NDO_GAIN[arm]:g} on {arm}" for arm in found.ndo_settling)
    cheaper = all(r < 1.0 for r in found.cost_vs_momentum.values())
    lines = [
        "- **Not the decoupled linear DOB** if you need f_dis itself: by construction its"
        " output holds gravity, Coriolis and coupling, so on the paper's cases its error is"
        f" {_span(found.decoupled_vs_ndo)} the NDO's (that number measures G, not its filter).",
        "- **Momentum observer** (K = 45, KDL's and libfranka's choice) when you want one"
        " bandwidth in every pose and every joint: after the step it settles in"
        f" {_seconds(found.momentum_settling)} on the two arms, while the NDO's"
        f" {_seconds(found.ndo_settling)} ({c_arm}) depend on M(q), since L = Y M⁻¹.",
        "- **DOB Q¹ on the rigid-body model is the momentum observer** (largest difference"
        f" {100 * found.momentum_dob1_gap:.1f} % over every measure): pick either.",
        "- **DOB Q² on the rigid-body model** when the velocity is noisy (differentiated"
        " encoders): at equal settling time the NDO passes"
        f" {_span(found.noise_vs_dob2)} its velocity noise into f̂ (and"
        f" {_span(found.noise_vs_momentum)} the momentum observer's), because p(q̇) = c·X·q̇"
        " feeds q̇ straight through while Q² rolls its noise off.",
        "- **The NDO** for a moving disturbance and clean velocity: made as fast as K = 45 on"
        f" the 3R arm's step (c = {NDO_MATCHED_GAIN:g}), its error on the paper's cases is"
        f" {_than(found.matched_vs_momentum)} than the momentum observer's (Y = c·X makes"
        " some directions faster than the slowest one, which sets the settling time), paid"
        " for with the noise above. At the paper's c = 50 it is slower and its error is"
        f" {_than(found.ndo_vs_momentum)}.",
        f"- **Cost**: one NDO update costs {_span(found.cost_in_aba)} one ABA call,"
        f" {_span(found.cost_vs_momentum)} the momentum observer's"
        f" ({'cheaper' if cheaper else 'not cheaper'}: one RNEA, one CRBA and one LU solve"
        " against CRBA, Coriolis matrix and gravity) and"
        f" {_span(found.cost_vs_dob1)} DOB Q¹'s (one RNEA). The slowest update measured,"
        f" {found.slowest_update:.1f} µs, is {100e-3 * found.slowest_update:.1f} % of a 1 kHz"
        " control period: at 1 kHz cost does not decide between them.",
    ]
    if tracking is not None:
        lines.insert(1, tracking_claim(tracking))
    return "\n".join(lines)
