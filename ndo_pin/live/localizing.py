"""``LocalizingDetector``: a contact detector that also says where the arm was touched, live.

It wraps a ``StreamingDetector`` (a ``ContactDetector``) inside ``LiveEstimator``'s step and
runs ``ndo_pin.contact.ContactTracker`` during each event: seeded when the detector confirms
the event (``STARTED``) with that sample's q and tared residual f̂ − μ, updated at every
sample while the event lasts (``current``: the estimate at the latest sample, for a live
view). q comes from the recorder's row of the sample (``RingRecorder``), so ``step`` passes
nothing new.

The event's summary (link, point, force at the residual's peak, misfit, spread: the fields
``ndo_pin.residual.localized.localized`` puts into its ``Contact``) is the one a log gets,
``ndo_pin.contact.localize_event`` over the event's rows in the recorder (start to end,
tared), and it is computed outside the control thread: when the event's ``Contact`` is
asked for through ``resolve`` or ``events`` (the waiting thread, ``LiveEstimator.finish``),
so no cycle waits for it. ``on_end`` (in the control thread) gets the event's ``Contact``
before that, unlocalized. An event whose start has left the recorder (a run longer than its
capacity) stays unlocalized.

The noise σ per joint [N·m] is measured once, when the detector's quiet window ends: f̂'s
standard deviation about its trend over the last half of the rows recorded until then (the
first half holds the observer's start; ``ndo_pin.residual.localized.quiet_noise``).

Between events a sample costs the wrapped detector's update and one attribute test; during
one, the tracker's update (``python -m ndo_pin bench`` times it).
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
import pinocchio as pin

from ndo_pin.errors import InvalidInputError, NdoError
from ndo_pin.live.result import StreamingDetector
from ndo_pin.live.ring import RingRecorder
from ndo_pin.models.fr3 import fr3_urdf, load_fr3, same_kinematics
from ndo_pin.residual.detector import ENDED, STARTED
from ndo_pin.residual.event import Contact
from ndo_pin.residual.localized import localized, quiet_noise

__all__ = ["LocalizingDetector", "localizing", "prepare_localizing", "surfaces_for"]


@functools.lru_cache(maxsize=1)
def _fr3() -> pin.Model:
    """One FR3 per process for the surfaces (never changed): the candidates made ready for
    it, and their finer level, are kept per model object (``ndo_pin.contact.fit``)."""
    return load_fr3()


def surfaces_for(model: pin.Model):
    """(model, surfaces): ``model`` and its own collision geometry (``contact_surfaces``),
    else the FR3 of franky-sim and its surfaces when ``model`` has the FR3's kinematics
    (the same joints and joint placements, e.g. franky's URDF without meshes).

    Raises:
        NdoError: neither (the message says why the model's own failed).
    """
    from ndo_pin.contact import contact_surfaces

    try:
        return model, contact_surfaces(model)
    except NdoError as own:
        try:
            fr3 = _fr3()
        except NdoError:
            raise own from None
        if not same_kinematics(fr3, model):
            raise own from None
        return fr3, contact_surfaces(fr3, urdf=fr3_urdf())


class LocalizingDetector:
    """A ``StreamingDetector`` whose events are localized (module docstring).

    Args:
        detector: the detector to wrap (it gives the events, tare and timing).
        model: the robot (``pinocchio.Model``) the surfaces belong to (its kinematics are
            the observer's model's).
        ring: the estimator's recorder: q of the sample being detected is its last row.
        surfaces: the candidate points (``ndo_pin.contact.ContactSurfaces``); the model's
            own if None.
        particles: the tracker's candidates kept during an event.
        on_end: called as ``on_end(contact)`` when an event ends, in the control thread
            (quick, never blocking), with the ``Contact`` not yet localized (``resolve``
            it in another thread); also settable later as the attribute ``on_end``.
    """

    def __init__(
        self,
        detector: StreamingDetector,
        model: Any,
        ring: RingRecorder,
        *,
        surfaces: Any = None,
        particles: int = 300,
        on_end: Callable[[Contact], None] | None = None,
    ) -> None:
        from ndo_pin.contact import contact_surfaces

        self._detector, self._model, self._ring = detector, model, ring
        self._surfaces = contact_surfaces(model) if surfaces is None else surfaces
        self._particles, self.on_end = int(particles), on_end
        self._sigma: np.ndarray | None = None
        self._tare = np.zeros(model.nv)
        self._ended: list[Contact] = []
        self._done: dict[int, Contact] = {}  # id of an ended contact -> localized
        self._open = False
        self.current: Any = None
        self._was_ready = bool(getattr(detector, "ready", True))
        self._tracker = _warm_tracker(model, self._surfaces, self._particles)

    @property
    def detector(self) -> StreamingDetector:
        """The wrapped detector."""
        return self._detector

    @property
    def sigma(self) -> np.ndarray | None:
        """The noise per joint assumed [N·m], (nv,) (None before it is known)."""
        return self._sigma

    @property
    def ready(self) -> bool:
        """Whether the wrapped detector is ready (its quiet window is over)."""
        return bool(getattr(self._detector, "ready", True))

    @property
    def events(self) -> Sequence[Contact]:
        """The ended events, localized (computed now if not yet), in time order."""
        return tuple(self.resolve(contact) for contact in list(self._ended))

    def resolve(self, contact: Contact) -> Contact:
        """The localized ``Contact`` of an ended event (``on_end``'s), computed once, outside
        the control thread; a contact this detector did not see end is returned as it is."""
        key = id(contact)
        if key in self._done:
            return self._done[key]
        if not any(c is contact for c in list(self._ended)):
            return contact
        found = self._summary(contact)
        self._done[key] = out = contact if found is None else localized(contact, found)
        return out

    def _summary(self, contact: Contact) -> Any:
        from ndo_pin.contact import localize_event

        ring = self._ring
        t = ring.ordered("t")
        rows = np.flatnonzero((t >= contact.start) & (t <= contact.end))
        lost = ring.dropped and (len(rows) == 0 or rows[0] == 0)
        if lost or len(rows) == 0:  # the event's start has left the recorder: not localized
            return None
        q = ring.ordered("q")[rows]
        residual = ring.ordered("f_hat")[rows] - contact.tare
        return localize_event(self._model, q, residual, sigma=self._sigma,
                              surfaces=self._surfaces, t=t[rows])  # fmt: skip

    def _measure_noise(self) -> None:
        ring = self._ring
        rows = min(ring.count, ring.capacity)
        t, f_hat = ring.ordered("t"), ring.ordered("f_hat")
        half = rows // 2
        sigma = None
        if rows - half >= 3:
            sigma = quiet_noise(t[half:], f_hat[half:], (float(t[half]), float(t[-1])))
        self._sigma = sigma
        self._tracker.set_sigma(sigma)

    def _q(self) -> np.ndarray:
        ring = self._ring
        return ring.q[(ring.count - 1) % ring.capacity].copy()

    def update(self, t: float, f_hat: np.ndarray) -> int:
        """The wrapped detector's ``update``, and the tracker's during an event."""
        code = self._detector.update(t, f_hat)
        if not self._was_ready and self.ready:
            self._was_ready = True
            self._measure_noise()
        # fresh arrays for the tracker, which keeps every sample of the event; start() resets
        # it (one tracker for every event: making one costs a tenth of a second)
        if code == STARTED:
            self._tare[:] = self._detector.tare
            self.current = self._tracker.start(self._q(), f_hat - self._tare, t)
            self._open = True
        elif code == ENDED:
            self._close()
        elif self._open:
            self.current = self._tracker.update(self._q(), f_hat - self._tare, t)
        return code

    def _close(self) -> None:
        contact = self._detector.events[-1]
        self._open = False
        self.current = None
        self._ended.append(contact)
        if self.on_end is not None:
            self.on_end(contact)

    def finish(self, t: float | None = None) -> int:
        """The wrapped detector's ``finish`` (an event it closes is localized too)."""
        code = self._detector.finish(t)
        if code == ENDED:
            self._close()
        return code


def _warm_tracker(model: Any, surfaces: Any, particles: int) -> Any:
    """A tracker, made and run once on a made-up sample before any cycle: the first one of a
    model and process builds the 3.3 mm candidates (a second or more), their neighbour table
    (a tenth of a second) and loads the compiled fit (seconds on a fresh install), none of
    which may happen in the control thread (franky drops the callbacks it cannot deliver);
    later ones cost milliseconds."""
    from ndo_pin.contact import ContactTracker

    tracker = ContactTracker(model, surfaces=surfaces, particles=particles)
    q, r = pin.neutral(model), np.full(model.nv, 0.1)
    tracker.start(q, r)
    tracker.update(q, r)
    return tracker


def prepare_localizing(model: Any, localize: Any = True) -> None:
    """Build now what ``LiveEstimator(localize=localize)`` on ``model`` needs (once per model
    and process: seconds the first time, see ``_warm_tracker``), so that making the
    estimator costs milliseconds: call it before reading the robot's clock for a quiet
    window that must not pass while the estimator is made."""
    _warm_tracker(*_surfaces_of(model, localize), 300)


def _surfaces_of(model: Any, localize: Any) -> tuple[Any, Any]:
    """(model, surfaces) of ``localize=``: True for ``surfaces_for(model)``, else the given
    ``ContactSurfaces`` (checked by the tracker)."""
    return surfaces_for(model) if localize is True else (model, localize)


def localizing(
    detector: StreamingDetector | None, model: Any, ring: RingRecorder, localize: Any
) -> LocalizingDetector:
    """``LiveEstimator(localize=...)``'s wrapper: True for the model's surfaces (or the FR3's:
    ``surfaces_for``), or the ``ContactSurfaces`` to use.

    Raises:
        InvalidInputError: no detector to wrap.
    """
    if detector is None:
        raise InvalidInputError("expected a detector with localize= (it localizes its events)")
    model, surfaces = _surfaces_of(model, localize)
    return LocalizingDetector(detector, model, ring, surfaces=surfaces)
