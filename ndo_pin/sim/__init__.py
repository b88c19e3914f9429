"""Simulation of the paper's experiments: plant, controller, scenarios, runs, metrics, figures.

The main entry points, re-exported here (figures stay in ``ndo_pin.sim.figures`` so that
importing the package does not import matplotlib):

* ``Plant`` with ``Payload``, ``JointFriction``, ``CoggingRipple``, ``SinusoidalRipple``,
  ``ContactForce``;
* ``Scenario``, ``RIPPLE``, ``FRICTION_PAYLOAD``, ``SCENARIOS``; references
  ``SinusoidalReference``, ``MultiSineReference``, ``TrajectoryReference`` and the builders
  ``sinusoids_within_limits``, ``multisine_within_limits``;
* ``simulate`` → ``SimulationResult`` (on the engine, ``run_loop`` → ``LoopRecord``);
  ``run_metrics`` → ``RunMetrics``;
* ``sweep_row`` → ``SweepRow`` (one payload; the sweep is ``ndo_pin.study.payload_sweep``).

Running the paper's cases and writing their files is ``ndo_pin.reproduction``, a layer up.
"""

from ndo_pin.friction import JointFriction
from ndo_pin.sim.contacts import ContactForce
from ndo_pin.sim.engine import LoopRecord, run_loop, sample_count
from ndo_pin.sim.excitation import multisine_within_limits, sinusoids_within_limits
from ndo_pin.sim.metrics import RunMetrics, run_metrics
from ndo_pin.sim.payload import Payload, with_payload
from ndo_pin.sim.plant import Plant
from ndo_pin.sim.reference import MultiSineReference, SinusoidalReference, TrajectoryReference
from ndo_pin.sim.results import SimulationResult
from ndo_pin.sim.ripple import CoggingRipple, SinusoidalRipple
from ndo_pin.sim.scenarios import FRICTION_PAYLOAD, RIPPLE, SCENARIOS, Scenario
from ndo_pin.sim.simulate import simulate
from ndo_pin.sim.sweep import SweepRow, sweep_row

__all__ = [
    "FRICTION_PAYLOAD",
    "RIPPLE",
    "SCENARIOS",
    "CoggingRipple",
    "ContactForce",
    "JointFriction",
    "LoopRecord",
    "MultiSineReference",
    "Payload",
    "Plant",
    "RunMetrics",
    "Scenario",
    "SimulationResult",
    "SinusoidalReference",
    "SinusoidalRipple",
    "SweepRow",
    "TrajectoryReference",
    "multisine_within_limits",
    "run_loop",
    "run_metrics",
    "sample_count",
    "simulate",
    "sinusoids_within_limits",
    "sweep_row",
    "with_payload",
]
