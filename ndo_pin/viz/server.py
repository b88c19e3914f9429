"""A meshcat server process on the loopback interface, owned and stopped by this object.

meshcat's own launcher registers an ``atexit`` kill but leaves the process running for the
whole interpreter life, listens on every interface, and its request socket blocks forever if
the server dies (``vis.wait()`` hangs the same way). :class:`LiveServer` starts
``ndo_pin/viz/_serve.py`` in its own session, waits for its URLs with a deadline, sets send and
receive timeouts on the ZMQ socket, and kills the process group on :meth:`close` (also on
garbage collection and at exit). If this process is killed (SIGTERM, SIGKILL) and none of
that runs, the server notices its parent is gone and exits (see ``_serve.py``).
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
from pathlib import Path

import zmq

from ndo_pin.errors import InvalidInputError, NdoError

__all__ = ["LiveServer", "ViewerError", "ViewerPortInUseError"]

_START_TIMEOUT = 20.0  # [s] a cold Python start with tornado and zmq takes about 1 s
_REPLY_TIMEOUT_MS = 10_000


class ViewerError(NdoError, RuntimeError):
    """The meshcat server could not be started or stopped answering."""


class ViewerPortInUseError(ViewerError, OSError):
    """The requested viewer port is already taken by another process."""


def _stop(process: subprocess.Popen, socket: zmq.Socket) -> None:
    socket.close(linger=0)
    if process.poll() is None:
        try:
            os.killpg(process.pid, signal.SIGTERM)
        except ProcessLookupError:
            pass
        try:
            process.wait(timeout=5.0)
        except subprocess.TimeoutExpired:
            os.killpg(process.pid, signal.SIGKILL)
            process.wait()
    for stream in (process.stdout, process.stderr):
        if stream is not None:
            stream.close()


def _parse_line(line: str, port: int | None, found: dict[str, str]) -> None:
    key, _, value = line.partition("=")
    if key == "error" and value.startswith("port-in-use"):
        raise ViewerPortInUseError(
            f"expected a free port for the viewer, but port {port} on 127.0.0.1 is in use;"
            " pass another port, or port=None to take the first free one from 7000 on"
        )
    if key == "error":
        raise ViewerError(f"the meshcat server could not start: {value}")
    if key in ("zmq_url", "web_url"):
        found[key] = value


def _read_urls(process: subprocess.Popen, port: int | None) -> dict[str, str]:
    """Read the server's two URL lines, raw from the pipe (a buffered readline could swallow
    the second line into a buffer that ``select`` does not see)."""
    found: dict[str, str] = {}
    pending = b""
    deadline = time.monotonic() + _START_TIMEOUT
    fd = process.stdout.fileno()
    with selectors.DefaultSelector() as selector:
        selector.register(fd, selectors.EVENT_READ)
        while len(found) < 2:
            remaining = deadline - time.monotonic()
            if remaining <= 0 or not selector.select(timeout=remaining):
                raise ViewerError(f"the meshcat server printed no URL within {_START_TIMEOUT} s")
            chunk = os.read(fd, 4096)
            if not chunk:
                process.wait(timeout=5.0)
                err = process.stderr.read().decode(errors="replace").strip()
                raise ViewerError(
                    f"the meshcat server exited with code {process.returncode}: {err[-500:]}"
                )
            pending += chunk
            *lines, pending = pending.split(b"\n")
            for line in lines:
                _parse_line(line.decode(errors="replace").strip(), port, found)
    return found


class LiveServer:
    """A running meshcat server on 127.0.0.1 and the connection to it; a context manager.

    Args:
        port: HTTP port of the viewer page; None takes the first free port from 7000 on.

    Raises:
        InvalidInputError: ``port`` is not an integer in [1, 65535].
        ViewerPortInUseError: ``port`` is taken.
        ViewerError: the server did not start.
    """

    def __init__(self, port: int | None = None) -> None:
        if port is not None and (
            isinstance(port, bool) or not isinstance(port, int) or not 1 <= port <= 65535
        ):
            raise InvalidInputError(f"expected a port number in [1, 65535] or None, got {port!r}")
        # Run the file, not the module: "-m ndo_pin.viz._serve" would import ndo_pin (and
        # Pinocchio) first, about 2 s; the file alone needs only meshcat, ~0.3 s.
        command = [sys.executable, "-u", str(Path(__file__).with_name("_serve.py"))]
        # The server exits when this process dies, even by SIGKILL (no atexit, no finalizer).
        command += ["--parent", str(os.getpid())]
        if threading.current_thread() is threading.main_thread():
            command.append("--pdeathsig")  # fires when the creating THREAD ends
        if port is not None:
            command += ["--port", str(port)]
        self.process = subprocess.Popen(
            command,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            start_new_session=True,  # its own process group: killpg reaches any child too
        )
        self.socket = zmq.Context.instance().socket(zmq.REQ)
        self._finalizer = weakref.finalize(self, _stop, self.process, self.socket)
        try:
            urls = _read_urls(self.process, port)
        except BaseException:
            self.close()
            raise
        self.zmq_url = urls["zmq_url"]
        self.web_url = urls["web_url"]
        self.socket.setsockopt(zmq.RCVTIMEO, _REPLY_TIMEOUT_MS)
        self.socket.setsockopt(zmq.SNDTIMEO, _REPLY_TIMEOUT_MS)
        self.socket.connect(self.zmq_url)

    def __enter__(self) -> LiveServer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    @property
    def pid(self) -> int:
        """The server process's id (also its process group's)."""
        return self.process.pid

    @property
    def running(self) -> bool:
        """Whether the server process is alive."""
        return self.process.poll() is None

    def send_packed(self, kind: str, path: str, packed: bytes) -> None:
        """Forward one packed meshcat command and wait for the server's acknowledgement."""
        if not self._finalizer.alive:
            raise ViewerError("the viewer was closed; create a new one")
        try:
            self.socket.send_multipart([kind.encode(), path.encode(), packed])
            self.socket.recv()
        except zmq.error.Again:
            self.close()
            raise ViewerError(
                f"the meshcat server did not answer within {_REPLY_TIMEOUT_MS / 1000} s"
            ) from None

    def close(self) -> None:
        """Stop the server process and close the socket (idempotent)."""
        self._finalizer()
