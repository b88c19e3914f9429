"""The engine section of ``python -m ndo_pin bench``: one closed-loop case, old loop against new.

The case: the paper's case 2 (friction + 2 kg payload) on the 3R arm, 10 s at 1 kHz, RK4 on
ABA, computed torque compensated by one NDO. "before" is a faithful copy of the loop the
package had before its one engine (``_Yardstick``: the plant's state copied at every read,
inputs checked at every step, friction and ripple behind method calls, a second ABA for the
f_dis record); it is a yardstick only, not part of the simulation. Both are timed in the
same run, interleaved (``ndo_pin.timing``), and must agree: the new engine does the same
arithmetic in the same order, so the joint angles are bit-identical.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from ndo_pin import timing
from ndo_pin.checks import finite_vector
from ndo_pin.errors import InvalidInputError
from ndo_pin.observers.nonlinear import NonlinearDisturbanceObserver
from ndo_pin.sim.controller import ComputedTorqueController
from ndo_pin.sim.payload import with_payload
from ndo_pin.sim.scenarios import FRICTION_PAYLOAD, Scenario
from ndo_pin.sim.simulate import scenario_model, simulate

__all__ = ["EngineBench", "bench_engine", "format_engine"]


class _Yardstick:
    """The plant and loop as they were: checked copies everywhere, two ABA per f_dis."""

    def __init__(self, scenario: Scenario, nominal: pin.Model) -> None:
        self.nominal, self.nominal_data = nominal, nominal.createData()
        self.model = with_payload(nominal, scenario.payload) if scenario.payload else nominal
        self.data = self.model.createData()
        self.scenario, self.friction, self.ripples = scenario, scenario.friction, scenario.ripples
        self._q = self._dq = None
        self._t = 0.0

    def _accel(self, q, dq, t, tau):
        for ripple in self.ripples:
            tau = tau + ripple.torque(q, t)
        if self.friction is not None:
            tau = tau - self.friction.torque(dq)
        return pin.aba(self.model, self.data, q, dq, tau)

    def disturbance(self, tau):
        tau = finite_vector("tau", tau, self.nominal.nv)
        ddq = self._accel(self._q, self._dq, self._t, tau)
        return pin.rnea(self.nominal, self.nominal_data, self._q, self._dq, ddq) - tau

    def step(self, tau, dt):
        tau = finite_vector("tau", tau, self.nominal.nv)
        if not (math.isfinite(dt) and dt > 0.0):
            raise InvalidInputError(f"expected a finite dt > 0 [s], got {dt!r}")
        h, q, dq, accel = dt / self.scenario.substeps, self._q, self._dq, self._accel
        for i in range(self.scenario.substeps):
            t0 = self._t + i * h
            a1 = accel(q, dq, t0, tau)
            v2 = dq + (0.5 * h) * a1
            a2 = accel(q + dq * (0.5 * h), v2, t0 + 0.5 * h, tau)
            v3 = dq + (0.5 * h) * a2
            a3 = accel(q + v2 * (0.5 * h), v3, t0 + 0.5 * h, tau)
            v4 = dq + h * a3
            a4 = accel(q + v3 * h, v4, t0 + h, tau)
            q = q + (dq + 2.0 * v2 + 2.0 * v3 + v4) * (h / 6.0)
            dq = dq + (h / 6.0) * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(dq))):
            raise InvalidInputError("the plant state became non-finite")
        self._q, self._dq, self._t = q, dq, self._t + dt

    def run(self, duration: float) -> np.ndarray:
        """The old simulate() loop with compensation; returns q (N, nq) [rad]."""
        s, model = self.scenario, self.nominal
        count = math.floor(duration / s.dt + 1e-9) + 1
        q_des, dq_des, ddq_des = s.reference_for(model).sample(np.arange(count) * s.dt)
        controller = ComputedTorqueController(model, s.kp, s.kd)
        observer = NonlinearDisturbanceObserver(model, gain=s.gain)
        self._q, self._dq, self._t = q_des[0].copy(), dq_des[0].copy(), 0.0
        observer.reset(self._q.copy(), self._dq.copy())
        f_hat, tau = observer.estimate, None
        q_log, f_dis = np.empty((count, model.nq)), np.empty((count, model.nv))
        for k in range(count):
            q, dq = self._q.copy(), self._dq.copy()
            if k > 0:
                f_hat = observer.update(q, dq, tau, s.dt)
            tau = controller.torque(q, dq, q_des[k], dq_des[k], ddq_des[k], f_hat)
            q_log[k] = q
            f_dis[k] = self.disturbance(tau)
            self.step(tau, s.dt)
        for positions in (q_log, q_des):  # the tip paths, as simulate() records them
            frame_id = model.getFrameId("tip")
            tips = np.empty((count, 3))
            for k, qk in enumerate(positions):
                pin.forwardKinematics(model, self.nominal_data, qk)
                tips[k] = pin.updateFramePlacement(model, self.nominal_data, frame_id).translation
        return q_log


class EngineBench(NamedTuple):
    """One timed case.

    Attributes:
        duration_s: simulated time [s].
        before_s: wall time of the yardstick loop [s] (best of the batches).
        after_s: wall time of ``simulate`` on the engine [s].
        max_q_difference: max |q_before − q_after| over the run [rad] (0 when bit-identical).
    """

    duration_s: float
    before_s: float
    after_s: float
    max_q_difference: float

    @property
    def speedup(self) -> float:
        """before_s / after_s."""
        return self.before_s / self.after_s


def bench_engine(duration: float = 10.0, repeat: int = 3) -> EngineBench:
    """Time the case both ways, interleaved, best of ``repeat`` after a warm-up."""
    scenario = FRICTION_PAYLOAD
    model = scenario_model(scenario)
    old = _Yardstick(scenario, model).run(duration)
    new = simulate(scenario, compensate=True, duration=duration, model=model).q
    timers = {
        "before": timing.timer("run(d)", run=_Yardstick(scenario, model).run, d=duration),
        "after": timing.timer(
            "simulate(s, True, duration=d, model=m)", simulate=simulate, s=scenario, d=duration,
            m=model,
        ),
    }  # fmt: skip
    us = timing.best_us(timers, 1, repeat)
    return EngineBench(
        float(duration), us["before"] * 1e-6, us["after"] * 1e-6, float(np.abs(old - new).max())
    )


def format_engine(row: EngineBench) -> str:
    """Two lines for the bench output."""
    return (
        f"closed loop, {row.duration_s:g} s at 1 kHz (RK4, CTC, one NDO), case 2 on arm3r:\n"
        f"  before {row.before_s:.3f} s | engine {row.after_s:.3f} s | {row.speedup:.2f}x faster"
        f" | max |Δq| = {row.max_q_difference:.1e} rad"
    )
