"""Simulation of the paper's experiments: plant, controller, scenarios, runs, metrics, figures.

The main entry points, re-exported here (figures stay in ``ndo_pin.sim.figures`` so that
importing the package does not import matplotlib):

* ``Plant`` with ``Payload``, ``JointFriction``, ``CoggingRipple``, ``SinusoidalRipple``;
* ``Scenario``, ``RIPPLE``, ``FRICTION_PAYLOAD``, ``SCENARIOS``;
* ``simulate`` → ``SimulationResult``; ``run_metrics`` → ``RunMetrics``;
* ``payload_sweep`` → ``[SweepRow]``.

Running the paper's cases and writing their files is ``ndo_pin.reproduction``, a layer up.
"""

from ndo_pin.friction import JointFriction
from ndo_pin.sim.metrics import RunMetrics, run_metrics
from ndo_pin.sim.payload import Payload, with_payload
from ndo_pin.sim.plant import Plant
from ndo_pin.sim.results import SimulationResult
from ndo_pin.sim.ripple import CoggingRipple, SinusoidalRipple
from ndo_pin.sim.scenarios import FRICTION_PAYLOAD, RIPPLE, SCENARIOS, Scenario
from ndo_pin.sim.simulate import simulate
from ndo_pin.sim.sweep import SweepRow, payload_sweep

__all__ = [
    "FRICTION_PAYLOAD",
    "RIPPLE",
    "SCENARIOS",
    "CoggingRipple",
    "JointFriction",
    "Payload",
    "Plant",
    "RunMetrics",
    "Scenario",
    "SimulationResult",
    "SinusoidalRipple",
    "SweepRow",
    "payload_sweep",
    "run_metrics",
    "simulate",
    "with_payload",
]
