"""Estimates on recorded logs of the Panda (fingers locked): truth, known friction, armature.

Every log is a run of the package's simulator recorded by ``ndo_pin.logs.record`` (seeded).
Numbers measured when these tests were written are in the comments.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pinocchio as pin
import pytest

import ndo_pin
import ndo_pin.sim as sim
from ndo_pin.logs import record

# Coulomb levels of the order of a Panda's; v_s = 0.1 rad/s keeps the light wrist's friction
# slope F_c/v_s well resolved by 4 RK4 sub-steps per 1 ms period.
FRICTION = ndo_pin.JointFriction(
    [1.5, 1.5, 1.0, 1.0, 0.5, 0.3, 0.2], [0.5, 0.5, 0.4, 0.4, 0.2, 0.1, 0.1], velocity_scale=0.1
)
EVENTS = (0.0, 1.5, 2.2, 2.6)  # start, payload attached, contact on, contact off [s]


@pytest.fixture(scope="module")
def panda7():
    return ndo_pin.load_model("panda_arm")  # the Panda with its fingers locked: nv = 7


def _scenario(model, **changes):
    base = sim.Scenario(name="panda_log", robot=model, kp=100.0, kd=20.0, duration=3.0, substeps=4)
    return dataclasses.replace(base, **changes)


def _rms(x, axis=None):
    return np.sqrt(np.mean(np.square(x), axis=axis))


@pytest.fixture(scope="module")
def eventful(panda7):
    """Friction, a 1 kg payload picked up at 1.5 s, a 15 N push on the hand 2.2–2.6 s."""
    scenario = _scenario(
        panda7,
        friction=FRICTION,
        payload=sim.Payload(mass=1.0, frame="panda_hand", attach_time=1.5),
        contacts=(sim.ContactForce("panda_hand", (0, 0, -15.0, 0, 0, 0), 2.2, 2.6),),
    )
    return sim.simulate(scenario, compensate=False, observers=[])


DRIVERS = {  # measured calm RMS error / RMS f_dis, momentum K = 45 | NDO c = 100
    "1kHz-clean": (dict(rate=1000.0), 0.10),  # 0.027 | 0.037
    "1kHz-degraded": (  # 0.071 | 0.107
        dict(
            rate=1000.0,
            encoder_resolution=2 * np.pi / 2**19,
            velocity_noise=0.002,
            current_resolution=1e-3,
            torque_constant=2.0,
        ),
        0.15,
    ),
    "100Hz-jitter": (  # 0.076 | 0.074
        dict(rate=100.0, jitter=2e-3, encoder_resolution=2 * np.pi / 2**19, velocity_noise=0.002),
        0.15,
    ),
}


@pytest.mark.parametrize("driver", list(DRIVERS))
def test_estimate_on_a_recorded_log_matches_the_true_disturbance(driver, eventful, panda7):
    kwargs, bound = DRIVERS[driver]
    log = record(eventful, panda7, seed=0, **kwargs)
    calm = np.ones(len(log), bool)  # away from the steps: 0.3 s after each event
    for event in EVENTS:
        calm &= ~((log.t >= event) & (log.t < event + 0.3))
    scale = _rms(log.f_dis[calm])  # 2.2 N·m
    for observer in (
        ndo_pin.MomentumObserver(panda7, 45.0),
        ndo_pin.NonlinearDisturbanceObserver(panda7, 100.0),
    ):
        result = ndo_pin.estimate(observer, log)
        assert _rms((result.f_hat - log.f_dis)[calm]) < bound * scale
    assert np.abs(log.f_ext).max() > 4.0  # the push reaches the joints (6.8 N·m)


def test_telling_the_observer_the_true_friction_removes_it(panda7):
    run = sim.simulate(_scenario(panda7, friction=FRICTION), compensate=False, observers=[])
    log = record(run, panda7)
    after = log.t > 0.3
    friction = _rms(FRICTION.torque(log.dq)[after], axis=0)  # 1.17 1.58 1.09 1.07 0.44 0.31 0.16
    before = _rms(ndo_pin.estimate(ndo_pin.MomentumObserver(panda7, 45.0), log).f_hat[after], 0)
    told = ndo_pin.MomentumObserver(panda7, 45.0, friction=FRICTION)
    after_ = _rms(ndo_pin.estimate(told, log).f_hat[after], axis=0)  # ≤ 0.0018 N·m
    np.testing.assert_allclose(before, friction, rtol=0.02)  # f̂ was the friction
    # 0.0008 0.0018 0.0006 0.0011 0.0003 0.0002 0.0001: the rest is τ_f(q̇) held at each
    # interval's first sample while the plant's friction varies within it.
    assert np.all(after_ < 0.005) and np.all(after_ < 0.01 * before)


def test_armature_in_the_model_is_not_estimated(panda7):
    with_rotors = pin.Model(panda7)
    with_rotors.armature[:] = [0.3, 0.3, 0.3, 0.3, 0.1, 0.1, 0.1]  # kg·m²
    run = sim.simulate(_scenario(with_rotors), compensate=False, observers=[])
    log = record(run, with_rotors)
    after = log.t > 0.3
    rotor = -with_rotors.armature * np.gradient(log.dq, log.t, axis=0)  # −A q̈
    aware = ndo_pin.estimate(ndo_pin.MomentumObserver(with_rotors, 45.0), log).f_hat
    plain = ndo_pin.estimate(ndo_pin.MomentumObserver(panda7, 45.0), log).f_hat
    scale = _rms(rotor[after], axis=0)  # 0.05–0.25 N·m
    assert np.all(_rms(aware[after], axis=0) < 1e-3 * scale)  # CRBA/RNEA include armature
    assert np.all(_rms((plain - rotor)[after], axis=0) < 0.1 * scale)  # measured ≤ 3.2 %
