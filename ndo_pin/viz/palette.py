"""The colours series get when none is given, so a case looks the same on every page."""

from __future__ import annotations

__all__ = ["PALETTE", "default_color"]

# Named defaults keep a case's three paths the same colour on every page and in the README;
# green/magenta/red stay distinguishable from each other and from the arm's blue and grey.
PALETTE = {
    "desired": "#00a651",
    "with NDO": "#e6007e",
    "without NDO": "#d62728",
    "true": "#222222",
    "estimated": "#17becf",
    "contact": "#ff7f0e",  # a localized contact's force (ndo_pin.viz.contact_marks)
}
"""Colours (hex) of the named series: a path or arrow whose name contains a key gets its colour."""
_CYCLE = ("#00a651", "#e6007e", "#d62728", "#17becf", "#8c564b", "#bcbd22", "#ff7f0e")
# Longest key first: "without NDO" contains "with NDO".
_KEYS = ("without NDO", "with NDO", "desired", "estimated", "contact", "true")


def default_color(name: str, index: int = 0) -> str:
    """The colour a named series gets when none is given.

    Args:
        name: the series label; one containing a :data:`PALETTE` key (case-insensitive)
            gets that key's colour.
        index: position of the series, picks from a fixed cycle otherwise.

    Returns:
        "#rrggbb".
    """
    lowered = name.lower()
    for key in _KEYS:
        if key.lower() in lowered:
            return PALETTE[key]
    return _CYCLE[index % len(_CYCLE)]
