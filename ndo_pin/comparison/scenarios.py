"""Closed-loop runs in which several observers read the same samples (estimation only).

The controller ignores the estimates, so every observer sees the same trajectory and the
same true f_dis: differences in the error come from the observers alone. The runs are
``ndo_pin.sim.simulate`` with ``compensate=False`` (the engine's timing: every observer gets
update(q_k, q̇_k + n_k, τ_k−1, dt), the controller picks τ_k from the same noisy sample).

Scenarios: the paper's two cases (``paper_case``, plant and controller from
``ndo_pin.sim.scenarios``) and a step wrench at the tip of a robot holding a pose
(``step_wrench``), for the 3R arm or the 7-DOF Panda.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ndo_pin.comparison.arms import Arm
from ndo_pin.errors import InvalidInputError
from ndo_pin.observers.base import ObserverFactory
from ndo_pin.sim.contacts import ContactForce
from ndo_pin.sim.reference import SinusoidalReference
from ndo_pin.sim.results import SimulationResult
from ndo_pin.sim.scenarios import SCENARIOS, Scenario
from ndo_pin.sim.simulate import simulate

__all__ = ["HOLD_POSES", "EstimationRun", "estimation_run", "paper_case", "step_wrench"]

# Poses held in the step-wrench scenario: away from singularities, arm raised.
HOLD_POSES = {
    "arm3r": (0.3, 0.5, -0.8),
    "panda (7 DOF)": (0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8),
}


@dataclass(frozen=True, eq=False)
class EstimationRun:
    """Samples of one run at t_k = k·dt.

    Attributes:
        name: the scenario's label.
        dt: control period [s].
        time: t_k [s], (N,).
        q: the sampled configurations q_k [rad], (N, nq).
        f_dis: the true disturbance (nominal model's view, eq. 3) [N·m], (N, nv).
        estimates: observer label -> its estimates f̂_k [N·m], (N, nv).
        event: time of the step for step scenarios, else 0 [s].
        velocity_noise: σ of the white noise added to the measured q̇ [rad/s].
    """

    name: str
    dt: float
    time: np.ndarray
    q: np.ndarray
    f_dis: np.ndarray
    estimates: Mapping[str, np.ndarray]
    event: float = 0.0
    velocity_noise: float = 0.0

    def error(self, label: str) -> np.ndarray:
        """f̂ − f_dis of one observer [N·m], (N, nv)."""
        return self.estimates[label] - self.f_dis


def estimation_run(
    name: str, result: SimulationResult, event: float = 0.0, velocity_noise: float = 0.0
) -> EstimationRun:
    """A simulated run's samples and every observer's estimates as an ``EstimationRun``.

    Args:
        name: the run's label.
        result: an uncompensated run (``simulate(..., compensate=False, observers=...)``).
        event: time of a step in the scenario [s], else 0.
        velocity_noise: σ of the noise the run added to q̇ [rad/s].
    """
    return EstimationRun(
        name,
        result.dt,
        result.time,
        result.q,
        result.f_dis,
        dict(result.estimates),
        event,
        float(velocity_noise),
    )


def paper_case(
    case: str,
    model: pin.Model,
    observers: Mapping[str, ObserverFactory],
    duration: float | None = None,
    velocity_noise: float = 0.0,
    seed: int = 0,
) -> EstimationRun:
    """The paper's case ``"ripple"`` or ``"friction_payload"``, uncompensated control.

    Args:
        case: a key of ``ndo_pin.sim.scenarios.SCENARIOS``.
        model: the nominal model (the bundled 3R arm for the paper's values).
        observers: label -> factory on ``model``.
        duration: simulated time [s]; the scenario's (10 s) if omitted.
        velocity_noise: σ of the white noise on the measured q̇ [rad/s].
        seed: seed of the noise.
    """
    if case not in SCENARIOS:
        raise InvalidInputError(f"expected a case in {sorted(SCENARIOS)}, got {case!r}")
    scenario = dataclasses.replace(SCENARIOS[case], velocity_noise=velocity_noise, seed=seed)
    result = simulate(scenario, False, duration=duration, model=model, observers=observers)
    return estimation_run(scenario.title, result, 0.0, velocity_noise)


def step_wrench(
    arm: Arm,
    wrench: np.ndarray,
    observers: Mapping[str, ObserverFactory],
    t_step: float = 0.1,
    duration: float = 0.6,
    velocity_noise: float = 0.0,
    seed: int = 0,
) -> EstimationRun:
    """A constant wrench switched on at ``t_step`` while the arm holds its pose.

    The controller is computed torque (K_p = 400 s⁻², K_d = 40 s⁻¹) around the hold pose of
    ``HOLD_POSES``; nominal and actual model are the same, so f_dis = J_fᵀ(q) w after the step.

    Args:
        arm: one of the arms of ``ndo_pin.comparison.arms`` (its name keys ``HOLD_POSES``).
        wrench: the wrench at ``arm.frame``, world-aligned [N, N·m], (6,).
        observers: label -> factory on ``arm.model``.
        t_step: switch-on time [s].
        duration: simulated time [s], > t_step.
        velocity_noise: σ of the white noise on the measured q̇ [rad/s].
        seed: seed of the noise.
    """
    if arm.name not in HOLD_POSES:
        raise InvalidInputError(f"expected an arm in {sorted(HOLD_POSES)}, got {arm.name!r}")
    q_hold = np.array(HOLD_POSES[arm.name])
    wrench = np.asarray(wrench, dtype=float)
    if wrench.shape != (6,) or not np.all(np.isfinite(wrench)):
        raise InvalidInputError(f"expected a finite wrench of shape (6,), got {wrench!r}")
    if not 0.0 <= t_step < duration:
        raise InvalidInputError(f"expected 0 <= t_step < duration, got {t_step!r}, {duration!r}")
    zero = (0.0,) * arm.model.nv
    name = f"step wrench at the tip of {arm.name}"
    scenario = Scenario(
        name=name,
        robot=arm.model,
        reference=SinusoidalReference(tuple(q_hold.tolist()), zero, zero, zero),
        contacts=(ContactForce(arm.frame, tuple(wrench.tolist()), start=t_step),),
        kp=400.0,
        kd=40.0,
        duration=duration,
        transient=0.0,
        substeps=2,
        velocity_noise=velocity_noise,
        seed=seed,
        tip_frame=arm.frame,
    )
    result = simulate(scenario, False, observers=observers)
    return estimation_run(name, result, t_step, velocity_noise)
