"""Joint logs of real (or simulated) arms: the data structure, cleaning, readers and writers.

* ``JointLog``: t, q, dq, tau, joint names, optional ground truth, what cleaning dropped;
* ``CleaningReport`` and ``LogCleaningWarning``: the rows dropped on the way in, and why;
* ``LogEditWarning``: a CSV of ndo_pin's own that was edited or cut, read, and what differs;
* ``record(run, model, ...)``: a simulated run logged the way a real driver logs it;
* ``configuration(model, q)`` / ``positions(model, q)``: one position per joint to
  Pinocchio's configuration and back (continuous joints are (cos, sin) there).

Readers and writers are ``JointLog`` methods (``read_csv``, ``read_parquet``, ``read_bag``,
``write_*``), implemented in ``csv_io``, ``parquet_io`` and ``bag_io``; ``read_log(path)``
picks one by the path. Conventions (timing, cleaning, velocity filter): docs/logs.md.
"""

from ndo_pin.logs.cleaning import CleaningReport, LogCleaningWarning
from ndo_pin.logs.edits import LogEditWarning
from ndo_pin.logs.joint_log import JointLog
from ndo_pin.logs.model_order import configuration, model_joint_names, positions
from ndo_pin.logs.reader import read_log
from ndo_pin.logs.recorder import record

__all__ = [
    "CleaningReport",
    "JointLog",
    "LogCleaningWarning",
    "LogEditWarning",
    "configuration",
    "model_joint_names",
    "positions",
    "read_log",
    "record",
]
