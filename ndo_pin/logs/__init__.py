"""Joint logs of real (or simulated) arms: the data structure, cleaning, readers and writers.

* ``JointLog``: t, q, dq, tau, joint names, optional ground truth, what cleaning dropped;
* ``CleaningReport`` and ``LogCleaningWarning``: the rows dropped on the way in, and why;
* ``configuration(model, q)``: one position per joint as Pinocchio's configuration.
"""

from ndo_pin.logs.cleaning import CleaningReport, LogCleaningWarning
from ndo_pin.logs.joint_log import JointLog
from ndo_pin.logs.model_order import configuration, model_joint_names

__all__ = [
    "CleaningReport",
    "JointLog",
    "LogCleaningWarning",
    "configuration",
    "model_joint_names",
]
