"""The observer in a robot's control loop, independent of any robot library.

* ``LiveEstimator``: one sample at a time (``step(t, q, dq, tau)``, a ``JointLog`` row),
  an observer, an optional online contact detector and a preallocated recorder; ``finish()``
  gives a ``LiveResult`` (the log, the estimate, the contacts, the step costs);
* ``CausalVelocityFilter``: a causal velocity estimate for noisy q̇, with its stated delay;
* ``StreamingDetector``: what the estimator needs of a detector; ``StepTiming``: step costs.

Design (timing convention, ring buffer, garbage collector, filter delay): docs/live.md.
Robot adapters (``ndo_pin.live.franka``) are imported only by name: importing this package
imports no robot library. So are ``ndo_pin.live.view`` (``LiveView``: the live meshcat page,
drawn by another process; it loads meshcat) and ``ndo_pin.live.paper`` (the paper's
computed-torque experiment on a Franka).
"""

from ndo_pin.live.cost import StepTiming
from ndo_pin.live.estimator import LiveEstimator
from ndo_pin.live.result import LiveResult, StreamingDetector
from ndo_pin.live.velocity import CausalVelocityFilter

__all__ = [
    "CausalVelocityFilter",
    "LiveEstimator",
    "LiveResult",
    "StepTiming",
    "StreamingDetector",
]
