"""Ctrl-C (SIGINT) as a flag that a waiting thread polls, instead of an exception.

franky checks signals while it waits on a motion: a ``KeyboardInterrupt`` raised there
would stop the robot itself and come back as franky's own error. While caught, SIGINT only
sets :attr:`InterruptFlag.raised`; the waiting loop stops the motion and raises
``KeyboardInterrupt`` itself. Python runs signal handlers in the main thread only, so
elsewhere nothing is installed.
"""

from __future__ import annotations

import signal
import threading

__all__ = ["InterruptFlag"]


class InterruptFlag:
    """SIGINT as a flag while caught (module docstring)."""

    def __init__(self) -> None:
        self.raised = False
        self._previous = None

    def catch(self) -> None:
        """Clear the flag and, in the main thread, take SIGINT over until :meth:`release`."""
        self.raised = False
        self._previous = None
        if threading.current_thread() is threading.main_thread():
            self._previous = signal.signal(signal.SIGINT, self._on_interrupt)

    def release(self) -> None:
        """Give SIGINT back to the handler it had (idempotent); the flag stays as it is."""
        if self._previous is not None:
            signal.signal(signal.SIGINT, self._previous)
            self._previous = None

    def _on_interrupt(self, signum, frame) -> None:
        self.raised = True
