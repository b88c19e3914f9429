"""The live meshcat server: loopback only, stopped on close, a clear error for a taken port.

Every server here is started by the test and stopped in a ``with`` block or a ``finally``;
the server's own deadlines (20 s to start, 10 s per reply) keep a broken server from hanging
the suite.
"""

from __future__ import annotations

import contextlib
import os
import socket
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from _procs import gone as _gone

from ndo_pin.errors import InvalidInputError, NdoError
from ndo_pin.viz import LiveServer, Scene, ViewerError, ViewerPortInUseError

pytestmark = pytest.mark.skipif(
    not sys.platform.startswith("linux"), reason="reads listening sockets from /proc (Linux)"
)


def _listening(pid: int) -> list[tuple[str, int]]:
    """(address, port) of every TCP socket process ``pid`` listens on, from /proc."""
    inodes = set()
    for fd in Path(f"/proc/{pid}/fd").iterdir():
        try:
            target = os.readlink(fd)
        except OSError:
            continue
        if target.startswith("socket:["):
            inodes.add(target[8:-1])
    found = []
    for table, width in (("tcp", 8), ("tcp6", 32)):
        for line in Path(f"/proc/{pid}/net/{table}").read_text().splitlines()[1:]:
            fields = line.split()
            local, state, inode = fields[1], fields[3], fields[9]
            if state == "0A" and inode in inodes:  # 0A: LISTEN
                address, port = local.split(":")
                assert len(address) == width
                found.append((address, int(port, 16)))
    return found


def test_server_listens_on_loopback_only_and_close_stops_it():
    with LiveServer() as server:
        pid = server.pid
        assert server.web_url.startswith("http://127.0.0.1:")
        assert server.zmq_url.startswith("tcp://127.0.0.1:")
        sockets = _listening(pid)
        http_port = int(server.web_url.split(":")[2].split("/")[0])
        zmq_port = int(server.zmq_url.rsplit(":", 1)[1])
        assert {port for _, port in sockets} == {http_port, zmq_port}
        # 0100007F is 127.0.0.1 in /proc's little-endian hex; no 0.0.0.0 or IPv6 listener.
        assert {address for address, _ in sockets} == {"0100007F"}
        assert server.running
    assert not server.running
    assert _gone(pid)
    with pytest.raises(ViewerError, match="the viewer was closed"):
        server.send_packed("set_property", "/x", b"")
    server.close()  # idempotent


def test_live_scene_streams_and_its_context_manager_kills_the_server():
    with Scene(live=True) as scene:
        pid = scene._server.pid
        assert scene.url.startswith("http://127.0.0.1:") and scene.url.endswith("/static/")
        scene.add_robot("arm3r", "arm")  # each command waits for the server's reply
        scene.add_path("desired", np.array([[1.0, 0.0, 1.0], [2.0, 0.0, 1.0]]))
        scene.set_camera([4.0, -4.0, 3.0])
        assert scene._server.running
    assert _gone(pid)
    assert scene.url is None
    # The recording outlives the server: the page can still be written.
    scene.display([0.0, 0.5, -1.0], "arm")
    assert "desired" in scene.static_html()
    cell = scene.jupyter_cell()
    assert "srcdoc" in cell.data  # no live viewer to embed any more


def test_a_taken_port_raises_port_in_use_naming_the_port():
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as blocker:
        blocker.bind(("127.0.0.1", 0))
        blocker.listen(1)
        port = blocker.getsockname()[1]
        start = time.monotonic()
        with pytest.raises(ViewerPortInUseError, match=f"port {port} on 127.0.0.1 is in use"):
            LiveServer(port)
        assert time.monotonic() - start < 15.0
    assert issubclass(ViewerPortInUseError, NdoError)


@pytest.mark.parametrize("port", [0, 70000, "7000", True])
def test_bad_ports_are_refused_before_anything_starts(port):
    with pytest.raises(InvalidInputError, match=r"port number in \[1, 65535\] or None"):
        LiveServer(port)


_OWNER = """
import sys, threading
from ndo_pin.viz.server import LiveServer
def start():
    global server
    server = LiveServer()
if sys.argv[1] == "thread":  # created from a thread that has ended: no PDEATHSIG, watchdog only
    worker = threading.Thread(target=start)
    worker.start()
    worker.join()
else:
    start()
print(server.pid, server.web_url, server.zmq_url, flush=True)
threading.Event().wait(120)
"""


def _dead(pid: int, timeout: float = 5.0) -> bool:
    """Gone or a zombie (a container's init may not reap the orphan at once)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
        except FileNotFoundError:
            return True
        if state in ("Z", "X"):
            return True
        time.sleep(0.05)
    return False


def _socket_inodes(pid: int) -> set[str]:
    inodes = set()
    for fd in Path(f"/proc/{pid}/fd").iterdir():
        with contextlib.suppress(OSError):
            target = os.readlink(fd)
            if target.startswith("socket:["):
                inodes.add(target[8:-1])
    return inodes


def _listening_inodes() -> set[str]:
    """Inodes of every listening TCP socket on the machine (another test's server may take
    the same port number at once, so ports alone prove nothing)."""
    found = set()
    for table in ("tcp", "tcp6"):
        for line in Path(f"/proc/net/{table}").read_text().splitlines()[1:]:
            fields = line.split()
            if fields[3] == "0A":
                found.add(fields[9])
    return found


@pytest.mark.parametrize(
    ("signal_name", "where"), [("SIGTERM", "main"), ("SIGKILL", "main"), ("SIGKILL", "thread")]
)
def test_the_server_dies_with_its_owner(signal_name, where):
    import signal
    import subprocess

    root = Path(__file__).resolve().parents[1]
    owner = subprocess.Popen(
        [sys.executable, "-c", _OWNER, where],
        stdout=subprocess.PIPE,
        env={**os.environ, "PYTHONPATH": str(root)},
        text=True,
    )
    try:
        line = owner.stdout.readline().split()
        assert len(line) == 3, f"expected 'pid web_url zmq_url' from the owner, got {line}"
        pid = int(line[0])
        listeners = _socket_inodes(pid) & _listening_inodes()
        assert len(listeners) == 2  # HTTP and ZMQ
        owner.send_signal(getattr(signal, signal_name))
        owner.wait(timeout=10)
        assert _dead(pid), f"the server {pid} outlived its owner killed by {signal_name}"
        # The thread-group leader turns zombie first; the sockets close as the last thread ends.
        deadline = time.monotonic() + 5.0
        while listeners & _listening_inodes() and time.monotonic() < deadline:
            time.sleep(0.05)
        assert not listeners & _listening_inodes(), "the server's sockets still listen"
    finally:
        if owner.poll() is None:
            owner.kill()
            owner.wait()
