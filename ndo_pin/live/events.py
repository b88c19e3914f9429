"""Contact events handed from a robot's control thread to the main thread, without locks.

The detector's callbacks (``ContactDetector(on_start=queue.started, on_end=queue.ended)``)
run inside the control loop: they only append a small tuple to a ``collections.deque``
(append and popleft are atomic in CPython, so neither side waits for the other). The main
thread takes them with :meth:`ContactQueue.drain` and prints, plots or reacts there.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable
from typing import Any, NamedTuple

__all__ = ["ContactEvent", "ContactQueue", "deliver", "describe"]


class ContactEvent(NamedTuple):
    """A contact event as the main thread sees it.

    Attributes:
        kind: ``"start"`` (confirmed at ``t``) or ``"end"``.
        t: when it was confirmed (start) or ended (end) [s], on the robot's clock.
        joint: index of the most distal joint it loads (velocity order).
        contact: the detector's ``Contact`` for an end (start, end, peak (nv,) [N·m], ...);
            ``None`` for a start.
    """

    kind: str
    t: float
    joint: int
    contact: Any = None


class ContactQueue:
    """A lock-free hand-off of contact events (module docstring).

    Args:
        maxlen: events kept if nobody drains them (the oldest go first).
    """

    def __init__(self, maxlen: int = 10_000) -> None:
        self._events: deque[ContactEvent] = deque(maxlen=maxlen)
        self.count = 0

    def started(self, start: float, joint: int) -> None:
        """The detector's ``on_start``: runs in the control thread, appends only."""
        self._events.append(ContactEvent("start", start, int(joint)))
        self.count += 1

    def ended(self, contact: Any) -> None:
        """The detector's ``on_end``: runs in the control thread, appends only."""
        self._events.append(ContactEvent("end", float(contact.end), int(contact.joint), contact))

    def drain(self) -> list[ContactEvent]:
        """Every event not taken yet, oldest first (call from the main thread)."""
        out = []
        while self._events:
            out.append(self._events.popleft())
        return out


def deliver(
    events: ContactQueue | None, on_contact: Callable[[ContactEvent, Any], None] | None, arm: Any
) -> None:
    """Drain ``events`` (if any) in the waiting thread, handing each to
    ``on_contact(event, arm)`` (if given; the events are drained either way)."""
    if events is None:
        return
    for event in events.drain():
        if on_contact is not None:
            on_contact(event, arm)


def describe(event: ContactEvent, names: tuple[str, ...]) -> str:
    """One line for a terminal: ``contact at 12.345 s on joint4`` / ``... ended (peak ...)``,
    the peak being f̂ − tare on that joint [N·m], and where it was if localized."""
    name = names[event.joint] if 0 <= event.joint < len(names) else str(event.joint)
    if event.kind == "start":
        return f"contact at {event.t:.3f} s on {name}"
    contact = event.contact
    peak = float(contact.peak[event.joint]) if contact is not None else float("nan")
    line = f"contact ended at {event.t:.3f} s on {name} (peak {peak:+.2f} N·m)"
    if getattr(contact, "localization", None) is not None:
        from ndo_pin.residual.localized import where_text

        line += f": {where_text(contact)}"
    return line
