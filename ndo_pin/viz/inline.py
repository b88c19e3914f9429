"""Jupyter output for a scene: an ``<iframe>`` of the static page or of the live viewer.

The static page goes in through ``srcdoc``, so the notebook needs neither a server nor a
network connection to show it (nbmake in CI renders nothing and does not block).
"""

from __future__ import annotations

import html
from collections.abc import Iterable

from ndo_pin.errors import InvalidInputError
from ndo_pin.viz.page import LegendEntry

__all__ = ["live_iframe", "static_iframe"]


def _check_height(height: int) -> int:
    if isinstance(height, bool) or not isinstance(height, int) or height < 50:
        raise InvalidInputError(f"expected a height >= 50 [px], got {height!r}")
    return height


def static_iframe(page: str, height: int = 480) -> str:
    """An ``<iframe>`` holding the whole self-contained ``page`` (HTML text)."""
    escaped = html.escape(page, quote=True)
    # Wrapped in a <div>: IPython warns about HTML that starts with "<iframe".
    return (
        f'<div><iframe srcdoc="{escaped}" '
        f'style="width:100%;height:{_check_height(height)}px;border:none"></iframe></div>'
    )


def live_iframe(url: str, legend: Iterable[LegendEntry], height: int = 480) -> str:
    """An ``<iframe>`` of the live viewer at ``url`` with the legend above it.

    The notebook's browser must reach ``url`` (127.0.0.1: the same machine).
    """
    labels = " ".join(
        f'<span style="color:{e.color}">&#9632; {html.escape(e.label)}</span>'
        if e.kind != "note"
        else f"<span>({html.escape(e.label)})</span>"
        for e in legend
    )
    return (
        f'<div>{labels}</div><iframe src="{html.escape(url, quote=True)}" '
        f'style="width:100%;height:{_check_height(height)}px;border:none"></iframe>'
    )
