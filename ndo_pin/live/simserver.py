"""franky-sim as the robot: a simulated FR3 served in its own process, killed whatever happens.

``with SimServer(spec) as sim:`` starts ``ndo_pin/live/simprocess.py`` (franky-sim's MuJoCo
FR3 behind the libfranka network protocol, 1 kHz, in lockstep with its client: ``SimSpec``),
waits for its ``READY <host>`` line and gives ``sim.host``, the address a ``franky.Robot``
connects to (the first free loopback address: several servers can run side by side). It runs
in its own process because in the client's it would compete for the GIL with the control
callback. On leaving the block, or when the owner dies (its stdin pipe closes; on Linux also
``PR_SET_PDEATHSIG``), the server stops; a server that does not stop within ``STOP_TIMEOUT``
is killed.

``sim.schedule(pushes)`` sends more pushes to the running server, ``sim.set_payload(m)``
changes the mass at the hand; ``sim.truth()`` reads what it applied so far
(``ndo_pin.live.pushes``).
"""

from __future__ import annotations

import json
import os
import select
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterable
from pathlib import Path

from ndo_pin.errors import MissingDependencyError, NdoError
from ndo_pin.live.pushes import Push, SimSpec, SimTruth, push_dict, read_truth

__all__ = ["STARTUP_TIMEOUT", "STOP_TIMEOUT", "TORQUE_DELAY", "SimServer", "SimServerError"]

STARTUP_TIMEOUT = 60.0  # [s]: building the MuJoCo scene and importing take a few seconds
STOP_TIMEOUT = 5.0  # [s]
TORQUE_DELAY = 1
"""Cycles by which franky-sim's ``tau_J`` lags: it reports the torque it applied over the step
that just ended (``Franka(host, torque_delay=TORQUE_DELAY)``)."""
# Run the script without its folder on sys.path (ndo_pin/live's module names stay unseen).
_RUN_SCRIPT = (
    "import runpy, sys; sys.path.pop(0); sys.argv = sys.argv[1:];"
    " runpy.run_path(sys.argv[0], run_name='__main__')"
)


class SimServerError(NdoError, RuntimeError):
    """The franky-sim server process did not start, or died."""


def _require_franky_sim() -> None:
    import importlib.util

    if importlib.util.find_spec("franky_sim") is None or importlib.util.find_spec("mujoco") is None:
        raise MissingDependencyError(
            "the simulated Franka needs franky-sim and mujoco: pip install franky-sim"
            ' (or pip install "ndo_pin[test]" on Linux x86_64, Python < 3.14)'
        )


class SimServer:
    """A franky-sim server process (module docstring).

    Args:
        spec: pushes, payload and starting pose (``SimSpec``); none by default.
        truth: the file the server writes what it applied to; a temporary file if omitted
            (removed on exit).
        startup_timeout: how long to wait for the server to listen [s].

    Attributes:
        host: the address to connect to, once started.
        truth_path: the truth file.
    """

    def __init__(
        self,
        spec: SimSpec | None = None,
        *,
        truth: str | os.PathLike | None = None,
        startup_timeout: float = STARTUP_TIMEOUT,
    ) -> None:
        self.spec = SimSpec() if spec is None else spec
        if not isinstance(self.spec, SimSpec):
            raise SimServerError(f"expected spec as a SimSpec, got {type(spec).__name__}")
        self._own_truth = truth is None
        if truth is None:
            handle, name = tempfile.mkstemp(prefix="ndo_pin-sim-", suffix=".jsonl")
            os.close(handle)
            truth = name
        self.truth_path = Path(truth)
        self._timeout = float(startup_timeout)
        self._process: subprocess.Popen | None = None
        self._stderr = None
        self.host: str | None = None

    def start(self) -> SimServer:
        """Start the process and wait until it listens.

        Raises:
            MissingDependencyError: franky-sim or mujoco is not installed.
            SimServerError: it exited or stayed silent for ``startup_timeout`` seconds.
        """
        _require_franky_sim()
        script = Path(__file__).with_name("simprocess.py")  # a script: no ndo_pin import
        command = [sys.executable, "-c", _RUN_SCRIPT, str(script),
                   json.dumps(self.spec.to_dict()), str(self.truth_path)]  # fmt: skip
        env = dict(os.environ, PYTHONUNBUFFERED="1")
        # stderr into a file: a pipe nobody reads would fill and block the server.
        self._stderr = tempfile.TemporaryFile(mode="w+", encoding="utf-8")
        # Its own session: a Ctrl-C at the terminal reaches the owner, which stops it.
        self._process = subprocess.Popen(
            command, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=self._stderr,
            text=True, env=env, start_new_session=True,
        )  # fmt: skip
        deadline = time.monotonic() + self._timeout
        while True:
            left = deadline - time.monotonic()
            ready, _, _ = select.select([self._process.stdout], [], [], max(left, 0.0))
            if not ready:
                self.close()
                raise SimServerError(f"franky-sim did not start within {self._timeout:g} s")
            line = self._process.stdout.readline()
            if line.startswith("READY "):
                self.host = line.split()[1]
                return self
            if not line:  # it exited
                self._process.wait()
                error = self.log().strip().splitlines()
                self.close()
                last = error[-1] if error else "no message"
                raise SimServerError(f"franky-sim exited before it listened: {last}")

    def schedule(self, pushes: Iterable[Push]) -> None:
        """Send more pushes (robot-clock start times, ``Push``) to the running server."""
        pushes = list(pushes)
        if any(not isinstance(p, Push) for p in pushes):
            raise SimServerError("expected pushes as Push objects")
        self._send({"pushes": [push_dict(p) for p in pushes]})

    def set_payload(self, mass: float) -> None:
        """Set the mass fixed to the hand [kg], ≥ 0, from the next step on (the model and
        franky-sim's own gravity compensation do not know it)."""
        mass = float(mass)
        if not (mass >= 0.0 and mass < 1e3):
            raise SimServerError(f"expected a payload mass in [0, 1000) kg, got {mass!r}")
        self._send({"payload": mass})

    def _send(self, message: dict) -> None:
        if self._process is None or self._process.poll() is not None:
            raise SimServerError("the franky-sim server is not running")
        self._process.stdin.write(json.dumps(message) + "\n")
        self._process.stdin.flush()

    def truth(self) -> SimTruth:
        """What the server reported applying so far (``read_truth``)."""
        return read_truth(self.truth_path)

    def log(self) -> str:
        """What the server wrote on stderr so far."""
        if self._stderr is None or self._stderr.closed:
            return ""
        self._stderr.flush()
        self._stderr.seek(0)
        return self._stderr.read()

    @property
    def pid(self) -> int | None:
        """The server process's id while it runs."""
        return None if self._process is None else self._process.pid

    @property
    def alive(self) -> bool:
        """Whether the server process is running."""
        return self._process is not None and self._process.poll() is None

    def close(self) -> None:
        """Stop the server (close its stdin, then SIGTERM, then SIGKILL); idempotent."""
        process, self._process = self._process, None
        if process is not None:
            try:
                process.stdin.close()
            except OSError:
                pass
            try:
                process.wait(STOP_TIMEOUT)
            except subprocess.TimeoutExpired:
                process.terminate()
                try:
                    process.wait(STOP_TIMEOUT)
                except subprocess.TimeoutExpired:
                    process.kill()
                    process.wait()
            process.stdout.close()

    def __enter__(self) -> SimServer:
        try:
            return self.start()
        except BaseException:
            self.close()
            raise

    def __exit__(self, *exc: object) -> None:
        self.close()
        if self._stderr is not None:
            self._stderr.close()
        if self._own_truth:
            self.truth_path.unlink(missing_ok=True)
