"""``LiveView``: the meshcat page of a running loop, drawn by another process at ≥ 20 Hz.

The control loop calls :meth:`LiveView.publish` with its latest (t, q, f̂) once per cycle;
that is a seqlock write into shared memory (:class:`~ndo_pin.live.slot.SharedSlot`): no
allocation, no lock, no system call, a few µs. A viewer process (``ndo_pin/live/_viewer.py``)
samples the slot on its own clock (30 Hz by default) and moves the arm and the tip-force arrow
on the page at :attr:`LiveView.url`. With a localizing estimator (``LiveEstimator(localize=
True)``), a second slot carries the tracker's estimate during an event (the point [m] and
the force there [N], world frame), drawn as an orange arrow at the point. Nothing the viewer
does can delay the loop: it holds
another interpreter's GIL, and a slow browser or server only makes it skip samples.

The viewer process and its meshcat server are stopped by :meth:`LiveView.close` (also at the
end of a ``with`` block, on garbage collection and at exit), and they exit by themselves
when this process dies, even by SIGKILL (the watchdog of ``ndo_pin.viz._serve``).
"""

from __future__ import annotations

import os
import selectors
import signal
import subprocess
import sys
import threading
import time
import weakref
from collections.abc import Callable
from typing import Any

import numpy as np

from ndo_pin.errors import InvalidInputError
from ndo_pin.live._viewer import ARROW_COLOR, CONTACT_COLOR
from ndo_pin.live.slot import FrameCounters, SharedSlot
from ndo_pin.models.frames import tip_frame
from ndo_pin.models.loading import load_model
from ndo_pin.viz.inline import live_iframe
from ndo_pin.viz.page import LegendEntry
from ndo_pin.viz.server import ViewerError, ViewerPortInUseError

__all__ = ["LiveView", "Watched", "end_frame"]

# A cold start imports Pinocchio and meshcat and may load meshes (FR3's: ~6 s on 2 busy cores).
_START_TIMEOUT = 60.0  # [s]


end_frame = tip_frame
"""Where a tip force is drawn by default (FR3's ``link8``, the flange): the models' tip."""


def _stop(process: subprocess.Popen, slot: SharedSlot, contact: SharedSlot) -> None:
    if process.poll() is None:
        process.send_signal(signal.SIGTERM)  # the viewer stops its meshcat server, then exits
        try:
            process.wait(timeout=10.0)
        except subprocess.TimeoutExpired:
            os.killpg(process.pid, signal.SIGKILL)
            process.wait()
    if process.stdout is not None:
        process.stdout.close()
    slot.close()
    contact.close()


def _first_line(process: subprocess.Popen, timeout: float) -> str:
    """The viewer's first stdout line, read raw with a deadline."""
    pending, fd = b"", process.stdout.fileno()
    deadline = time.monotonic() + timeout
    with selectors.DefaultSelector() as selector:
        selector.register(fd, selectors.EVENT_READ)
        while b"\n" not in pending:
            remaining = deadline - time.monotonic()
            if remaining <= 0 or not selector.select(timeout=remaining):
                raise ViewerError(f"the live viewer printed no URL within {timeout} s")
            chunk = os.read(fd, 4096)
            if not chunk:
                raise ViewerError(f"the live viewer exited (code {process.wait()}) before its URL")
            pending += chunk
    return pending.split(b"\n", 1)[0].decode(errors="replace").strip()


class LiveView:
    """The arm and its estimated tip force on a live meshcat page; a context manager.

    Args:
        robot: a robot name or URDF path (what ``ndo_pin.load_model`` and
            ``ndo_pin.viz.load_visual`` take; a URDF without visuals is drawn as a stick
            figure). q and f̂ are that model's (nq,) and (nv,).
        frame: where the force is drawn; default :func:`end_frame`.
        rate: the viewer's drawing rate [Hz], in [1, 120].
        arrow_scale: drawn length per newton [m/N], > 0.
        port: the page's HTTP port on 127.0.0.1; None takes the first free one from 7000.

    Raises:
        InvalidInputError: a robot that is not a name or a path, an unknown frame, a rate or
            scale out of range.
        ViewerPortInUseError: ``port`` is taken.
        ViewerError: the viewer did not start.
    """

    def __init__(
        self,
        robot: str | os.PathLike,
        *,
        frame: str | None = None,
        rate: float = 30.0,
        arrow_scale: float = 0.02,
        port: int | None = None,
    ) -> None:
        if not isinstance(robot, str | os.PathLike):
            raise InvalidInputError(
                f"expected the robot as a name or a URDF path (the viewer process loads it),"
                f" got {type(robot).__name__}"
            )
        model = load_model(robot)
        frame = end_frame(model) if frame is None else frame
        if not model.existFrame(frame):
            raise InvalidInputError(f"expected a frame of {model.name!r}, got {frame!r}")
        if not (isinstance(rate, int | float) and 1.0 <= rate <= 120.0):
            raise InvalidInputError(f"expected rate in [1, 120] [Hz], got {rate!r}")
        if not (isinstance(arrow_scale, int | float) and np.isfinite(arrow_scale)
                and arrow_scale > 0.0):  # fmt: skip
            raise InvalidInputError(f"expected arrow_scale > 0 [m/N], got {arrow_scale!r}")
        self.frame, self.nq, self.nv = frame, model.nq, model.nv
        self._slot = SharedSlot(model.nq, model.nv)
        self._contact = SharedSlot(3, 3)  # the localized contact: point [m], force [N]
        command = [sys.executable, "-u", "-m", "ndo_pin.live._viewer", "--robot", os.fspath(robot)]
        command += ["--frame", frame, "--slot", str(self._slot.path), "--rate", repr(float(rate))]
        command += ["--contact-slot", str(self._contact.path)]
        command += ["--scale", repr(float(arrow_scale)), "--parent", str(os.getpid())]
        if threading.current_thread() is threading.main_thread():
            command.append("--pdeathsig")  # fires when the creating THREAD ends
        if port is not None:
            command += ["--port", str(port)]
        self._process = subprocess.Popen(
            command, stdout=subprocess.PIPE, stdin=subprocess.DEVNULL, start_new_session=True
        )
        self._finalizer = weakref.finalize(self, _stop, self._process, self._slot, self._contact)
        try:
            line = _first_line(self._process, _START_TIMEOUT)
            key, _, value = line.partition("=")
            if key != "web_url":
                if "ViewerPortInUseError" in value:
                    raise ViewerPortInUseError(value.partition(": ")[2])
                raise ViewerError(f"the live viewer could not start: {value or line}")
        except BaseException:
            self.close()
            raise
        self.url = value
        self._publish = self._slot.publish  # a bound method made once, not per cycle

    def __enter__(self) -> LiveView:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def publish(self, t: float, q: np.ndarray, f_hat: np.ndarray) -> None:
        """Hand the latest sample to the viewer; allocation-free, never waits.

        Args:
            t: time [s].
            q: configuration [rad], float64 (nq,).
            f_hat: estimated disturbance [N·m], float64 (nv,).
        """
        self._publish(t, q, f_hat)

    @property
    def publisher(self):
        """``publish`` itself, ``(t, q, f_hat) -> None``, to hand to a loop as its callback."""
        return self._publish

    @property
    def pid(self) -> int:
        """The viewer process's id."""
        return self._process.pid

    @property
    def running(self) -> bool:
        """Whether the viewer process is alive."""
        return self._process.poll() is None

    def frames(self) -> FrameCounters:
        """The viewer's own counters: frames drawn, first and last frame time, their rate."""
        return self._slot.frames()

    def watch(self, estimator: Any) -> Watched:
        """``estimator`` (a ``LiveEstimator``) with every step's (t, q, f̂) published here,
        and, if it localizes, the contact's point and force during an event."""
        return Watched(estimator, self._publish, self._contact.publish)

    def jupyter_cell(self, height: int = 480):
        """The live page inline in Jupyter (the browser must reach 127.0.0.1)."""
        from IPython.display import HTML

        arrow = LegendEntry("f̂ as a tip force", ARROW_COLOR, "arrow")
        contact = LegendEntry("contact force (localized)", CONTACT_COLOR, "arrow")
        return HTML(live_iframe(self.url, [arrow, contact], height))

    def close(self) -> None:
        """Stop the viewer and its meshcat server and delete the slot (idempotent)."""
        self._finalizer()


class Watched:
    """A live estimator whose ``step`` also publishes to a :class:`LiveView`.

    Everything else (``running``, ``finish``, ...) is the estimator's own, so a robot
    adapter takes it in the estimator's place (``Franka.hold(view.watch(est), ...)``).
    Publishing adds the slot's seqlock write to each step: no allocation, no wait.

    Args:
        estimator: anything with ``step(t, q, dq, tau) -> f_hat``.
        publish: ``(t, q, f_hat) -> None`` (:attr:`LiveView.publisher`).
        contact: ``(t, point, force) -> None`` for the localized contact (its detector's
            ``current``, a ``LocalizingDetector``'s), or None.
    """

    def __init__(
        self,
        estimator: Any,
        publish: Callable[..., None],
        contact: Callable[..., None] | None = None,
    ) -> None:
        self.estimator = estimator
        self._step, self._publish = estimator.step, publish
        detector = getattr(estimator, "detector", None)
        self._tracked = detector if hasattr(detector, "current") else None
        self._contact, self._shown = contact, False
        self._none = np.zeros(3)

    def step(self, t, q, dq, tau) -> np.ndarray:
        """``estimator.step``, then the sample to the view; returns f̂ [N·m] (nv,)."""
        f_hat = self._step(t, q, dq, tau)
        self._publish(t, q, f_hat)
        if self._tracked is not None and self._contact is not None:
            found = self._tracked.current
            if found is not None and found.link is not None:
                self._contact(t, found.point, found.force)
                self._shown = True
            elif self._shown:  # the event ended: the arrow goes
                self._contact(t, self._none, self._none)
                self._shown = False
        return f_hat

    def __getattr__(self, name: str) -> Any:
        return getattr(self.estimator, name)
