"""Reproduction of the paper: runs the cases, writes metrics, figures and pages.

The layer above ``sim``, ``viz`` and ``comparison``: it combines them, they never import it.

* ``run_case`` → ``CaseResult`` (one case without and with NDO compensation);
* ``reproduce`` → ``ReproductionResult`` (both cases, the payload sweep, the files);
* ``metrics_document`` / ``format_table``: metrics.json and the printed table;
* ``comparison_writer``, ``standard_writers``, ``pages.write_case_pages``: extra outputs
  (``pages`` is not imported here: it needs meshcat, the rest does not).
"""

from ndo_pin.reproduction.cases import CaseResult, run_case
from ndo_pin.reproduction.report import format_table, metrics_document
from ndo_pin.reproduction.run import ReproductionResult, check_duration, reproduce
from ndo_pin.reproduction.writers import (
    FIGURE_FORMATS,
    FigureFormat,
    OutputWriter,
    compared_observers,
    comparison_writer,
    standard_writers,
)

__all__ = [
    "FIGURE_FORMATS",
    "CaseResult",
    "FigureFormat",
    "OutputWriter",
    "ReproductionResult",
    "check_duration",
    "compared_observers",
    "comparison_writer",
    "format_table",
    "metrics_document",
    "reproduce",
    "run_case",
    "standard_writers",
]
