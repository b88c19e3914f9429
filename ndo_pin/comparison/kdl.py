"""KDL's external-wrench-estimator test protocol, run on any observer and a 7-DOF arm.

The protocol of Orocos KDL's ``SolverTest::ExternalWrenchEstimatorTest`` (orocos_kdl/tests/
solvertest.cpp, for ``ChainExternalWrenchEstimator``): sampling at 1 kHz, a Cartesian PD
controller (K_p = 1500 N/m, K_d = 300 N·s/m on the tip position, target 2 cm away along each
axis) with gravity compensation, random initial joint velocities in ±0.5 rad/s, a random
tip wrench (forces in ±15 N, moments in ±0.9 N·m) switched on at t = 0.2 s, and the check at
t = 0.4 s: every wrench component within 0.5 and every joint torque within 0.3 N·m of the
truth. Three cases, as in KDL: a pure force, a pure moment about x and y, and a force with
moments about x and z.

Differences from KDL, stated: the arm is the Panda (``arms.panda_arm``), not the KUKA LWR;
the wrench is constant in world-aligned axes (KDL holds it constant in the tool frame,
which turns with the 2 cm motion); poses are seeded random configurations with a
well-conditioned Jacobian instead of KDL's hand-picked LWR poses; the plant is
``ndo_pin.sim.Plant`` on the engine (RK4, torque held) instead of explicit Euler on
Vereshchagin's solver.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ndo_pin.comparison.arms import Arm
from ndo_pin.observers.base import DisturbanceObserver
from ndo_pin.sim.contacts import ContactForce
from ndo_pin.sim.engine import run_loop
from ndo_pin.sim.plant import Plant
from ndo_pin.wrench import estimate_wrench

__all__ = ["KdlCase", "KdlOutcome", "kdl_cases", "run_kdl_protocol"]

RATE = 1000.0  # [Hz]
T_ON, T_CHECK = 0.2, 0.4  # [s]
WRENCH_TOLERANCE, TORQUE_TOLERANCE = 0.5, 0.3  # [N or N·m], [N·m]
KP, KD = 1500.0, 300.0  # [N/m], [N·s/m]


@dataclass(frozen=True)
class KdlCase:
    """One test case.

    Attributes:
        q0: initial configuration [rad], (nq,).
        dq0: initial velocity [rad/s], (nv,).
        wrench: tip wrench from T_ON on, world-aligned [N, N·m], (6,).
    """

    q0: np.ndarray
    dq0: np.ndarray
    wrench: np.ndarray


@dataclass(frozen=True)
class KdlOutcome:
    """One observer on one case, at T_CHECK.

    Attributes:
        observer: the observer's label.
        case: index of the case.
        wrench_error: ŵ − w per component [N, N·m], (6,).
        torque_error: f̂ − J_fᵀ w per joint [N·m], (nv,).
        passed: every |wrench_error| ≤ 0.5 and every |torque_error| ≤ 0.3.
    """

    observer: str
    case: int
    wrench_error: np.ndarray
    torque_error: np.ndarray
    passed: bool


def kdl_cases(arm: Arm, seed: int = 0, min_singular_value: float = 0.1) -> tuple[KdlCase, ...]:
    """The three cases, seeded: random poses with σ_min(J_f) ≥ ``min_singular_value``."""
    rng = np.random.default_rng(seed)
    model, data = arm.model, arm.model.createData()
    frame_id = model.getFrameId(arm.frame)
    # Pinocchio's randomConfiguration has its own unseeded generator: draw in the limits here.
    low = np.maximum(model.lowerPositionLimit, -np.pi)
    high = np.minimum(model.upperPositionLimit, np.pi)
    cases = []
    # Component masks of KDL's three cases: force; moment x, y; force + moment x, z.
    for mask in ((1, 1, 1, 0, 0, 0), (0, 0, 0, 1, 1, 0), (1, 1, 1, 1, 0, 1)):
        while True:
            q = rng.uniform(low, high)
            jac = pin.computeFrameJacobian(model, data, q, frame_id, pin.LOCAL_WORLD_ALIGNED)
            if np.linalg.svd(jac, compute_uv=False)[-1] >= min_singular_value:
                break
        wrench = np.concatenate([rng.uniform(-15.0, 15.0, 3), rng.uniform(-0.9, 0.9, 3)])
        dq0 = rng.uniform(-0.5, 0.5, model.nv)
        cases.append(KdlCase(q, dq0, wrench * np.array(mask, dtype=float)))
    return tuple(cases)


def _pd_torque(
    model: pin.Model,
    data: pin.Data,
    frame_id: int,
    q: np.ndarray,
    dq: np.ndarray,
    target: np.ndarray,
) -> np.ndarray:
    """τ = J_linᵀ (−K_p e − K_d ė) + G(q): KDL's test controller."""
    pin.forwardKinematics(model, data, q, dq)
    position = pin.updateFramePlacement(model, data, frame_id).translation
    velocity = pin.getFrameVelocity(model, data, frame_id, pin.LOCAL_WORLD_ALIGNED).linear
    jac = pin.computeFrameJacobian(model, data, q, frame_id, pin.LOCAL_WORLD_ALIGNED)
    force = -KP * (position - target) - KD * velocity
    return jac[:3].T.dot(force) + pin.computeGeneralizedGravity(model, data, q)


def run_kdl_protocol(
    arm: Arm,
    observers: Mapping[str, Callable[[pin.Model], DisturbanceObserver]],
    seed: int = 0,
) -> list[KdlOutcome]:
    """Run every case once, all observers reading the same samples (none feeds back).

    Args:
        arm: the robot and its tip frame.
        observers: label -> factory building an observer on the nominal model.
        seed: seed of the cases.

    Returns:
        One outcome per (case, observer), cases in order.
    """
    model, data = arm.model, arm.model.createData()
    frame_id = model.getFrameId(arm.frame)
    dt = 1.0 / RATE
    steps = round(T_CHECK * RATE)
    outcomes = []
    for index, case in enumerate(kdl_cases(arm, seed)):
        wrench = case.wrench
        contact = ContactForce(arm.frame, tuple(wrench.tolist()), start=T_ON)
        plant = Plant(model, contacts=(contact,), substeps=2)
        plant.reset(case.q0, case.dq0)
        pin.framesForwardKinematics(model, data, case.q0)
        target = data.oMf[frame_id].translation + 0.02
        running = {name: make(model) for name, make in observers.items()}

        def control(k, q, dq, target=target):
            return _pd_torque(model, data, frame_id, q, dq, target)

        # steps + 1 samples: the observers' last update is at T_CHECK.
        record = run_loop(plant, control, list(running.values()), steps + 1, dt)
        q = record.q[-1]
        jac = pin.computeFrameJacobian(model, data, q, frame_id, pin.LOCAL_WORLD_ALIGNED)
        torque = jac.T.dot(wrench)
        for name, observer in running.items():
            estimate = observer.estimate
            wrench_error = estimate_wrench(model, q, estimate, frame_id, data=data).wrench - wrench
            torque_error = estimate - torque
            passed = bool(
                np.all(np.abs(wrench_error) <= WRENCH_TOLERANCE)
                and np.all(np.abs(torque_error) <= TORQUE_TOLERANCE)
            )
            outcomes.append(KdlOutcome(name, index, wrench_error, torque_error, passed))
    return outcomes
