"""Robustness studies: Monte Carlo over model error, friction, payload, noise, ripple, gains.

* ``StudySpec`` (with ``Range``, ``ObserverChoice``) describes a study as data;
  ``preset("arm3r" | "panda")`` the two of ``python -m ndo_pin study``;
* ``run_study(spec, samples, out_dir, scheduler)`` → ``StudyResult`` (a pyarrow table, one
  row per sample × observer, written as Parquet and CSV, resumable); ``summarize`` its
  headline numbers;
* ``run_tasks`` runs any picklable task on ``"serial"``, ``"processes"``, a Dask
  ``"local"`` cluster or a Dask address; ``payload_sweep`` is ``reproduce``'s sweep on it.

The layer above ``sim``: it only draws scenarios and runs them through the engine.
"""

from ndo_pin.study.execution import SCHEDULERS, run_tasks
from ndo_pin.study.presets import PRESETS, preset
from ndo_pin.study.run import StudyResult, run_study, summarize
from ndo_pin.study.sampling import Draw, draw, perturbed_model
from ndo_pin.study.spec import ObserverChoice, Range, StudySpec
from ndo_pin.study.sweep import payload_sweep

__all__ = [
    "PRESETS",
    "SCHEDULERS",
    "Draw",
    "ObserverChoice",
    "Range",
    "StudyResult",
    "StudySpec",
    "draw",
    "payload_sweep",
    "perturbed_model",
    "preset",
    "run_study",
    "run_tasks",
    "summarize",
]
