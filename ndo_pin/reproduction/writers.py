"""The files ``reproduce`` writes from its runs: figures in a chosen format, pages, comparison.

An ``OutputWriter`` is called as ``writer(cases, sweep, out_dir)`` after the runs and returns
the paths it wrote; ``standard_writers`` gives those of ``python -m ndo_pin reproduce``.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from pathlib import Path
from typing import Any, NamedTuple

from ndo_pin.errors import InvalidInputError
from ndo_pin.reproduction.cases import CaseResult
from ndo_pin.sim.sweep import SweepRow

__all__ = [
    "COMPARISON_SETTINGS",
    "FIGURE_FORMATS",
    "PNG",
    "FigureFormat",
    "OutputWriter",
    "compared_observers",
    "comparison_writer",
    "frontier_writer",
    "standard_writers",
    "write_paper_figures",
]

OutputWriter = Callable[[Mapping[str, CaseResult], list[SweepRow], Path], Iterable[Path]]
"""Writes extra outputs (e.g. an HTML viewer per case) from the runs into a folder and
returns the paths written; pass such writers to ``reproduce(extras=...)``."""

FIGURE_FORMATS = ("png", "pdf", "svg")
MAX_DPI = 1200  # a 11 × 8 in figure at 1200 dpi is already a 127-megapixel PNG

# The comparison's own scenarios (step wrenches, gain sweeps) keep their full length; its
# paper cases run as long as reproduce's runs. Fewer timing batches than notebook 03.
COMPARISON_SETTINGS: Mapping[str, Any] = {"cost_number": 500, "cost_repeat": 5}


class FigureFormat(NamedTuple):
    """How figures are saved.

    Attributes:
        format: file type and extension, one of ``FIGURE_FORMATS``.
        dpi: raster resolution [dots per inch] (PNG, and images embedded in PDF/SVG).
    """

    format: str = "png"
    dpi: int = 110

    def checked(self) -> FigureFormat:
        """This format, or ``InvalidInputError`` if it is not one ``reproduce`` writes."""
        if self.format not in FIGURE_FORMATS:
            raise InvalidInputError(
                f"expected a figure format in {FIGURE_FORMATS}, got {self.format!r}"
            )
        if isinstance(self.dpi, bool) or not isinstance(self.dpi, int):
            raise InvalidInputError(f"expected dpi as an integer, got {self.dpi!r}")
        if not 1 <= self.dpi <= MAX_DPI:
            raise InvalidInputError(f"expected dpi between 1 and {MAX_DPI}, got {self.dpi}")
        return self

    def save(self, fig: Any, out_dir: Path, stem: str) -> Path:
        """Save a matplotlib figure as ``out_dir/<stem>.<format>``; return the path."""
        path = Path(out_dir) / f"{stem}.{self.format}"
        fig.savefig(path, dpi=self.dpi, format=self.format)
        return path


PNG = FigureFormat()
"""The default: PNG at 110 dpi."""


def write_paper_figures(
    cases: Mapping[str, CaseResult],
    sweep: list[SweepRow],
    out_dir: Path,
    style: FigureFormat = PNG,
) -> list[Path]:
    """The paper's Figs. 2–8 for each case and the payload sweep, from the runs given."""
    from ndo_pin.sim.figures import case_figures, sweep_figure

    paths = []
    for name, case in cases.items():
        for kind, fig in case_figures(case.scenario.title, case.without, case.with_ndo).items():
            paths.append(style.save(fig, out_dir, f"{name}_{kind}"))
    if sweep:
        paths.append(style.save(sweep_figure(sweep), out_dir, "payload_sweep"))
    return paths


def comparison_writer(
    style: FigureFormat = PNG, settings: Mapping[str, Any] | None = None
) -> OutputWriter:
    """A writer of ``observer_comparison.<format>``.

    The comparison's paper-case measures come from the runs handed to the writer when those
    carry every compared observer (``reproduce(observers=COMPARED)``, as the command line
    does): nothing is run twice and ``--duration`` holds. Otherwise its paper cases run as
    long as the given cases. Its step-wrench scenarios are its own.

    Args:
        style: format and resolution.
        settings: keyword arguments of ``ndo_pin.comparison.study.run_comparison``;
            ``COMPARISON_SETTINGS`` if omitted (``paper_duration`` defaults to the cases').
    """

    def write(cases: Mapping[str, CaseResult], sweep: list[SweepRow], out_dir: Path) -> list[Path]:
        from ndo_pin.comparison.figure import comparison_figure
        from ndo_pin.comparison.scenarios import estimation_run
        from ndo_pin.comparison.study import run_comparison

        del sweep
        chosen = dict(COMPARISON_SETTINGS if settings is None else settings)
        if cases:
            chosen.setdefault("paper_duration", min(case.duration for case in cases.values()))
            labels = set(compared_observers())
            chosen.setdefault(
                "paper_runs",
                {
                    name: estimation_run(case.scenario.title, case.without)
                    for name, case in cases.items()
                    if labels <= set(case.without.estimates)
                },
            )
        figure = comparison_figure(run_comparison(**chosen))
        return [style.save(figure, out_dir, "observer_comparison")]

    return write


def frontier_writer(style: FigureFormat = PNG) -> OutputWriter:
    """A writer of ``gain_frontier.<format>``: certified rate against noise, designed Y vs c·X.

    About 15 s: the bundled arm's frontier is designed at every budget, the Panda's once and
    scaled (``ndo_pin.comparison.frontier``).
    """

    def write(cases: Mapping[str, CaseResult], sweep: list[SweepRow], out_dir: Path) -> list[Path]:
        from ndo_pin.comparison import arms
        from ndo_pin.comparison.frontier import frontier_figure, gain_comparison, gain_frontier

        del cases, sweep
        frontiers, compared = {}, {}
        for arm, redesign in ((arms.arm3r(), True), (arms.panda_arm(), False)):
            frontiers[arm.name] = gain_frontier(arm, scales=(1.0, 0.5, 2.0), redesign=redesign)
            compared[arm.name] = gain_comparison(arm)
        return [style.save(frontier_figure(frontiers, compared), out_dir, "gain_frontier")]

    return write


def compared_observers() -> dict[str, Any]:
    """Label -> factory of the observers the comparison figure measures on the paper cases
    (``ndo_pin.comparison.study.observers_for("arm3r", decoupled=True, matched=True)``); the
    paper's NDO at c = 50 first, so it is the run's own NDO."""
    from ndo_pin.comparison.study import observers_for

    return observers_for("arm3r", decoupled=True, matched=True)


def standard_writers(viewer: bool = True, style: FigureFormat = PNG) -> list[OutputWriter]:
    """The extra outputs of the command line: the observer comparison figure and, unless
    ``viewer`` is False, one offline meshcat page per case."""
    writers = [comparison_writer(style), frontier_writer(style)]
    if viewer:
        from ndo_pin.reproduction.pages import write_case_pages

        writers.append(write_case_pages)
    return writers
