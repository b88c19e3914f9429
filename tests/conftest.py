"""Shared test fixtures: a reference plant that produces observer samples.

The plant is integrated with classical RK4 on Pinocchio's ABA at a fine sub-step, with the
torque held over each sample interval (zero-order hold), as a drive does.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pinocchio as pin
import pytest

import ndo_pin


class Samples(NamedTuple):
    """Samples of a run: q (N+1, nq) [rad], dq (N+1, nv) [rad/s], tau (N, nv) held over
    [t_k, t_k+1] [N·m], f_dis (N+1, nv) true disturbance at the samples [N·m], dt [s]."""

    q: np.ndarray
    dq: np.ndarray
    tau: np.ndarray
    f_dis: np.ndarray
    dt: float


def run_plant(
    model, f_dis, dt, duration, substeps=10, amplitude=0.4, frequency=1.5, kp=400.0, kd=40.0
):
    """Track q_d(t) = q0 + A sin(ω t + φᵢ) with PD + inverse dynamics under f_dis(t, q, dq)."""
    data = model.createData()
    nv = model.nv
    q0 = pin.neutral(model)
    phase = np.arange(nv, dtype=float)
    q, dq = q0.copy(), np.zeros(nv)
    qs, dqs, taus, fs = [q.copy()], [dq.copy()], [], [f_dis(0.0, q, dq)]
    h = dt / substeps
    for k in range(round(duration / dt)):
        t = k * dt
        s = np.sin(frequency * t + phase)
        c = np.cos(frequency * t + phase)
        q_des = pin.integrate(model, q0, amplitude * s)
        v_des, a_des = amplitude * frequency * c, -amplitude * frequency**2 * s
        error = pin.difference(model, q, q_des)
        tau = pin.rnea(model, data, q, dq, a_des + kp * error + kd * (v_des - dq))
        for j in range(substeps):
            tj = t + j * h

            def accel(tt, qq, vv, tau=tau):
                return pin.aba(model, data, qq, vv, tau + f_dis(tt, qq, vv))

            k1v, k1q = accel(tj, q, dq), dq
            k2v = accel(tj + h / 2, pin.integrate(model, q, k1q * h / 2), dq + k1v * h / 2)
            k2q = dq + k1v * h / 2
            k3v = accel(tj + h / 2, pin.integrate(model, q, k2q * h / 2), dq + k2v * h / 2)
            k3q = dq + k2v * h / 2
            k4v = accel(tj + h, pin.integrate(model, q, k3q * h), dq + k3v * h)
            k4q = dq + k3v * h
            q = pin.integrate(model, q, (k1q + 2 * k2q + 2 * k3q + k4q) * h / 6)
            dq = dq + (k1v + 2 * k2v + 2 * k3v + k4v) * h / 6
        qs.append(q.copy())
        dqs.append(dq.copy())
        taus.append(tau)
        fs.append(f_dis((k + 1) * dt, q, dq))
    return Samples(np.array(qs), np.array(dqs), np.array(taus), np.array(fs), dt)


def run_observer(observer, samples: Samples) -> np.ndarray:
    """Feed samples to an observer; returns the estimates at samples 1..N, (N, nv)."""
    observer.reset(samples.q[0], samples.dq[0])
    return np.array(
        [
            observer.update(samples.q[k + 1], samples.dq[k + 1], samples.tau[k], samples.dt)
            for k in range(len(samples.tau))
        ]
    )


@pytest.fixture(scope="session")
def arm3r():
    return ndo_pin.load_model("arm3r")


@pytest.fixture(scope="session")
def xarm7():
    return ndo_pin.load_model("xarm7")


# -- the true Panda of tests/_robots.py, shared by the identification and residual tests --
@pytest.fixture(scope="module")
def truth():
    """(true Panda model, its JointFriction): what the seeded logs are recorded on."""
    from _robots import true_panda

    return true_panda()


@pytest.fixture(scope="module")
def identified():
    """The Panda identified from the seeded logs (cached in tests/_logs.py)."""
    from _logs import identified_panda

    return identified_panda()


# xdist groups (``--dist loadgroup`` in pyproject.toml). Tests that start a robot
# (franky-sim), a meshcat server or a browser form one group, run on one worker one at a time:
# franky-sim in lockstep keeps about one core busy, and two of them, or a server and a browser
# beside one, would share the two cores a CI machine has. It goes first, as the longest unit
# (about 5 minutes), so the other worker fills in around it. Every other module is a group of
# its own: split between workers, a module-scoped fixture (a recorded log, an identification)
# would be computed on each of them.
_ONE_AT_A_TIME = ("test_live_", "test_readme_live", "test_viz_", "07_live_franka")


def pytest_collection_modifyitems(config, items):
    def robot(item) -> bool:
        return item.path.name.startswith(_ONE_AT_A_TIME)

    for item in items:
        group = "robot" if robot(item) else item.nodeid.split("::")[0]
        item.add_marker(pytest.mark.xdist_group(group))
    items.sort(key=lambda item: not robot(item))  # stable: the robot group first
