"""Checks of a drawn matplotlib figure shared by the figure tests."""

from __future__ import annotations

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.text import Text


def texts_outside(fig: Figure, slack: float = 1.0) -> list[str]:
    """The titles, labels, legend entries and annotations of ``fig`` that reach past its edges
    once drawn (clipped in the saved file). Tick labels are left out: matplotlib keeps labels
    of ticks outside the view, which it does not draw. A wrapped text (``wrap=True``) is
    measured as drawn, line by line.
    """
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    renderer, edge = canvas.get_renderer(), fig.bbox
    ticks = {
        id(label)
        for ax in fig.axes
        for axis in (ax.xaxis, ax.yaxis, *([ax.zaxis] if hasattr(ax, "zaxis") else []))
        for label in axis.get_ticklabels(which="both")
    }
    outside = []
    for text in fig.findobj(Text):
        if id(text) in ticks or not text.get_visible() or not text.get_text().strip():
            continue
        if text.get_wrap():
            lines = text._get_wrapped_text().splitlines()
            widths = [renderer.get_text_width_height_descent(s, text.get_fontproperties(), False)[0]
                      for s in lines]  # fmt: skip
            if max(widths) > edge.width + slack:
                outside.append(text.get_text())
            continue
        box = text.get_window_extent(renderer)
        if (
            box.x0 < edge.x0 - slack
            or box.x1 > edge.x1 + slack
            or box.y0 < edge.y0 - slack
            or box.y1 > edge.y1 + slack
        ):
            outside.append(text.get_text())
    return outside
