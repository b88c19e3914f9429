"""KDL's external-wrench-estimator protocol on the 7-DOF Panda (fingers locked), seeded.

1 kHz, a random tip wrench (±15 N, ±0.9 N·m) from t = 0.2 s, checked at t = 0.4 s: every
wrench component within 0.5 and every joint torque within 0.3 N·m (see ndo_pin.comparison.kdl
for the protocol and how it differs from KDL's LWR test).
"""

from __future__ import annotations

import numpy as np
import pytest

from ndo_pin.comparison.arms import panda_arm
from ndo_pin.comparison.kdl import TORQUE_TOLERANCE, WRENCH_TOLERANCE, run_kdl_protocol
from ndo_pin.observers.momentum import MomentumObserver
from ndo_pin.observers.nonlinear import NonlinearDisturbanceObserver

SEEDS = (0, 1, 2)
OBSERVERS = {
    "momentum K=45": lambda model: MomentumObserver(model, 45.0),  # KDL's gain
    # The paper's Y = c·X: c = 50 is too slow on the Panda's heavy proximal joints (2 of 9
    # cases fail); c = 100 passes with margin.
    "NDO c=100": lambda model: NonlinearDisturbanceObserver(model, 100.0),
    "NDO c=10": lambda model: NonlinearDisturbanceObserver(model, 10.0),
    # Same gain, implicit Euler on ψ (docs/math.md, section 3: the ψ-form errs by ~(M − dt·Y)q̈).
    "NDO c=100 implicit": lambda model: NonlinearDisturbanceObserver(
        model, 100.0, method="implicit"
    ),
}


@pytest.fixture(scope="module")
def outcomes():
    arm = panda_arm()
    assert arm.model.nv == 7
    return [o for seed in SEEDS for o in run_kdl_protocol(arm, OBSERVERS, seed=seed)]


@pytest.mark.parametrize("name", ["momentum K=45", "NDO c=100"])
def test_passes_every_case(outcomes, name):
    mine = [o for o in outcomes if o.observer == name]
    assert len(mine) == 3 * len(SEEDS)
    worst_wrench = max(np.abs(o.wrench_error).max() for o in mine)
    worst_torque = max(np.abs(o.torque_error).max() for o in mine)
    # Measured: momentum 0.25 / 0.073, NDO c=100 0.14 / 0.081 (wrench / torque).
    assert worst_wrench <= WRENCH_TOLERANCE
    assert worst_torque <= TORQUE_TOLERANCE
    assert all(o.passed for o in mine)


def test_the_protocol_can_fail_a_slow_observer(outcomes):
    slow = [o for o in outcomes if o.observer == "NDO c=10"]
    assert sum(not o.passed for o in slow) >= 3  # measured: 6 of 9 fail
    assert max(np.abs(o.torque_error).max() for o in slow) > 1.0


def test_implicit_euler_on_psi_fails_where_the_momentum_step_passes(outcomes):
    implicit = [o for o in outcomes if o.observer == "NDO c=100 implicit"]
    # Measured: 6 of 9 fail, worst joint-torque error 12.3 N·m (momentum step: 0.081).
    assert sum(not o.passed for o in implicit) >= 5
    assert max(np.abs(o.torque_error).max() for o in implicit) > 10 * TORQUE_TOLERANCE
