"""Subprocess entry point: meshcat's ZMQ/websocket bridge bound to the loopback interface only.

meshcat 0.3.2 binds its ZMQ socket to 127.0.0.1 but its HTTP/websocket server to every
interface (tornado's default address), and it silently moves to the next port when the
requested one is taken. This entry point fixes both: HTTP on 127.0.0.1, and a requested port
that is in use is reported on stdout (``error=port-in-use``) and ends the process with code 3.

It also dies with its owner (``--parent PID``), even when the owner is killed with SIGKILL
and runs no clean-up: on Linux the kernel sends it SIGTERM when the owner's thread exits
(``prctl(PR_SET_PDEATHSIG)``, only if asked with ``--pdeathsig``: it fires when the creating
thread ends, not the process), and on every system a watchdog thread polls ``os.getppid()``
every 0.2 s and exits (code 4) once the owner is gone and the process was re-parented.

Run by :class:`ndo_pin.viz.server.LiveServer`; not a public command.
"""

from __future__ import annotations

import argparse
import ctypes
import errno
import os
import signal
import sys
import threading
import time

import zmq
from meshcat.servers.zmqserver import ZMQWebSocketBridge

LOOPBACK = "127.0.0.1"
EXIT_PORT_IN_USE = 3
EXIT_ORPHANED = 4
_WATCH_PERIOD = 0.2  # [s]
_PR_SET_PDEATHSIG = 1


def _die_with(parent: int, pdeathsig: bool) -> None:
    """Exit as soon as process ``parent`` is gone (see the module docstring)."""
    if pdeathsig and sys.platform.startswith("linux"):
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(_PR_SET_PDEATHSIG, signal.SIGTERM, 0, 0, 0)
    if os.getppid() != parent:  # the owner died before the line above
        os._exit(EXIT_ORPHANED)

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(_WATCH_PERIOD)
        os._exit(EXIT_ORPHANED)  # no clean-up needed: the kernel closes the sockets

    threading.Thread(target=watch, name="parent-watchdog", daemon=True).start()


class _LoopbackBridge(ZMQWebSocketBridge):
    def make_app(self):
        app = super().make_app()
        listen = app.listen

        def listen_on_loopback(port, address=None, **kwargs):
            return listen(port, address=LOOPBACK, **kwargs)

        app.listen = listen_on_loopback
        return app


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument(
        "--port", type=int, default=None, help="HTTP port (default: first free >= 7000)"
    )
    parser.add_argument(
        "--zmq-port", type=int, default=None, help="ZMQ port (default: first free >= 6000)"
    )
    parser.add_argument("--parent", type=int, default=None, help="exit when this process dies")
    parser.add_argument(
        "--pdeathsig", action="store_true", help="also ask Linux for SIGTERM at the parent's death"
    )
    args = parser.parse_args(argv)
    if args.parent is not None:
        _die_with(args.parent, args.pdeathsig)
    zmq_url = None if args.zmq_port is None else f"tcp://{LOOPBACK}:{args.zmq_port}"
    try:
        bridge = _LoopbackBridge(zmq_url=zmq_url, host=LOOPBACK, port=args.port)
    except (OSError, zmq.error.ZMQError) as exc:
        in_use = exc.errno == errno.EADDRINUSE or "in use" in str(exc).lower()
        print(f"error={'port-in-use' if in_use else 'os-error'} {exc}", flush=True)
        return EXIT_PORT_IN_USE if in_use else 1
    print(f"zmq_url={bridge.zmq_url}", flush=True)
    print(f"web_url={bridge.web_url}", flush=True)
    try:
        bridge.run()
    except KeyboardInterrupt:
        pass
    return 0


if __name__ == "__main__":
    sys.exit(main())
