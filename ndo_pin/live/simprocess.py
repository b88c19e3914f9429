"""The franky-sim server process: ``python .../ndo_pin/live/simprocess.py SPEC_JSON TRUTH_PATH``.

Run by :class:`ndo_pin.live.simserver.SimServer` as a script, not a public command. It imports
nothing of ndo_pin (the package's import costs seconds; the spec was checked by the owner's
``SimSpec``), only franky-sim, MuJoCo and NumPy. It builds franky-sim's
MuJoCo FR3 (with the spec's payload fixed to the hand), binds the first free loopback
address, prints ``READY <host>`` on stdout and serves at 1 kHz paced to the wall clock.

Lockstep (``SimSpec.lockstep``): franky-sim's own loop steps with whatever commands have
arrived, so a client that answers late (a loaded machine) has its command applied a step later
or not at all. With lockstep, while a motion runs, the loop first waits (select on the UDP
socket) for the client's command answering the state just sent (libfranka numbers it so):
up to ``LOCKSTEP_STALL`` for a client that answered the cycle before (a loaded machine
stalls a Python process for tens of ms), up to ``LOCKSTEP_TIMEOUT`` for one that did not
(the motion ended, the client went away). A step without the answer of a client that was
answering is written to the truth file (``{"late": t}``: ``SimTruth.late``). The robot's
clock stays the step count, so a slow machine stretches the wall time, not the results
(franky-sim's step costs ~0.9 ms, a lockstepped cycle with franky ~1.8 ms: ``docs/live.md``).

Its stdin is the owner's pipe: each line is JSON, ``{"pushes": [...]}`` adds pushes
(``ndo_pin.live.pushes``), ``{"payload": m}`` sets the mass at the hand [kg]; end of file
(the owner closed it, or died) stops the server. On Linux it also asks the kernel for
SIGKILL when the owner's thread ends (``prctl(PR_SET_PDEATHSIG)``), so nothing is left
running whatever happens to the owner.

The robot's clock of a step: franky-sim numbers its state messages from 0 at each client
connection, and libfranka's ``RobotState.time`` is that number in ms. The pre-step callback
reads the number of the message that will follow the step (franky-sim 1.0.4 keeps it in
``FrankaServer._FrankaServer__message_id``); pushes are scheduled and recorded on it.
"""

from __future__ import annotations

import ctypes
import json
import os
import select
import signal
import socket
import struct
import sys
import threading
import time
import xml.etree.ElementTree as ET
from typing import NamedTuple

import numpy as np

_PR_SET_PDEATHSIG = 1
_MESSAGE_ID = "_FrankaServer__message_id"
_UDP_SOCKET = "_FrankaServer__udp_socket"  # franky-sim 1.0.4's names
_UDP_RECEIVER = "_FrankaServer__udp_receiver"
_COMMAND_SIZE = 8 + 7 * 8 + 7 * 8 + 16 * 8 + 6 * 8 + 2 * 8 + 1 + 1 + 7 * 8 + 1  # libfranka's
LOCKSTEP_TIMEOUT = 0.05  # [s]: a client silent this long has stopped answering
LOCKSTEP_STALL = 2.0  # [s]: how long a client that answered the cycle before may stall
PERIOD = 1e-3  # [s]: a step


class Push(NamedTuple):
    """A push as ``ndo_pin.live.pushes.push_dict`` sends it (checked there)."""

    body: str
    force: tuple[float, float, float]
    start: float
    duration: float
    point: tuple[float, float, float] | None = None

    @property
    def end(self) -> float:
        return self.start + self.duration


def _die_with_owner() -> None:
    if sys.platform.startswith("linux"):
        ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)


def _add_payload(sim, mass: float, com: list) -> None:
    """A small lump of ``mass`` [kg] fixed to the hand at ``com`` (true inertia, not a force).

    It is always there (a microgram when ``mass`` is 0) so that a ``{"payload": m}`` message
    can set its mass while the server runs: it has no joint, so MuJoCo only adds it to the
    hand's composite inertia, which a tiny mass leaves as it was."""
    mass = max(float(mass), 1e-9)
    for body in sim.worldbody.iter("body"):
        if body.get("name") == "robot0_hand":
            load = ET.SubElement(body, "body", name="ndo_payload",
                                 pos=" ".join(repr(float(v)) for v in com))  # fmt: skip
            inertia = 1e-4 * mass  # a lump about 2 cm across
            ET.SubElement(load, "inertial", pos="0 0 0", mass=repr(float(mass)),
                          diaginertia=f"{inertia} {inertia} {inertia}")  # fmt: skip
            return
    raise RuntimeError("franky-sim's scene has no body robot0_hand for the payload")


class _Pusher:
    """The pre-step callback: applies pushes, records Jᵀ F and contact spells."""

    def __init__(self, sim, robot, truth_path: str) -> None:
        import mujoco

        self._mj = mujoco
        self._sim, self._robot = sim, robot
        self._truth = open(truth_path, "a", encoding="utf-8")  # open for the process's life
        self._lock = threading.Lock()
        self._pending: list[Push] = []
        self._active: list[tuple[int, Push, int, list]] = []
        self._counter = 0
        self._jacp = self._jacr = None
        self._resting_contacts: int | None = None
        self._payload: float | None = None
        self._touching = False
        self._prev_ms = -1

    def set_payload(self, mass: float) -> None:
        self._payload = max(float(mass), 1e-9)  # applied before the next step

    def add(self, pushes) -> None:
        with self._lock:
            self._pending.extend(pushes)
            self._pending.sort(key=lambda p: p.start)

    def _robot_ms(self) -> int:
        server = self._robot.server
        value = getattr(server, _MESSAGE_ID, None)
        if value is None:  # not franky-sim 1.0.4: count steps since the last reset
            value = self._prev_ms + 1
        if not server.udp_connected:
            return -1
        return int(value)

    def __call__(self, sim) -> None:
        model, data = sim.model, sim.data
        if self._jacp is None:
            self._jacp, self._jacr = np.zeros((3, model.nv)), np.zeros((3, model.nv))
            joint = self._mj.mjtObj.mjOBJ_JOINT
            ids = [self._mj.mj_name2id(model, joint, f"robot0_fr3_joint{i}") for i in range(1, 8)]
            self._dofs = [int(model.jnt_dofadr[i]) for i in ids]
            self._resting_contacts = int(data.ncon)
        if self._payload is not None:
            self._load(model)
        ms = self._robot_ms()
        self._prev_ms = ms
        t = ms * 1e-3
        data.xfrc_applied[:] = 0.0
        if ms >= 0:
            self._start_due(model, t)
            for entry in list(self._active):
                body, push, _, rows = entry
                if t > push.end - 1e-9:
                    self._active.remove(entry)
                    self._write_push(push, rows)
                    continue
                point = self._apply(model, data, body, push)
                tau = self._jacp[:, self._dofs].T @ np.asarray(push.force)
                rows.append((t, float(data.time), tau.tolist(), point))
        touching = int(data.ncon) > self._resting_contacts
        if touching != self._touching:
            self._touching = touching
            self._write({"contact": "start" if touching else "end", "t": t,
                         "t_sim": float(data.time), "ncon": int(data.ncon)})  # fmt: skip

    def _apply(self, model, data, body: int, push: Push) -> list:
        """Apply the push's force (at its point: the moment about the centre of mass too);
        its Jacobian into ``_jacp``; the world point it acts at."""
        force = np.asarray(push.force)
        data.xfrc_applied[body, :3] = force
        if push.point is None:
            self._mj.mj_jacBodyCom(model, data, self._jacp, self._jacr, body)
            return data.xipos[body].tolist()
        point = data.xpos[body] + data.xmat[body].reshape(3, 3) @ np.asarray(push.point)
        data.xfrc_applied[body, 3:] = np.cross(point - data.xipos[body], force)
        self._mj.mj_jac(model, data, self._jacp, self._jacr, point, body)
        return point.tolist()

    def _load(self, model) -> None:
        body = self._mj.mj_name2id(model, self._mj.mjtObj.mjOBJ_BODY, "ndo_payload")
        mass, self._payload = self._payload, None
        model.body_mass[body] = mass
        model.body_inertia[body] = 1e-4 * mass
        self._write({"payload": mass, "t_sim": float(self._sim.data.time)})

    def _start_due(self, model, t: float) -> None:
        with self._lock:
            while self._pending and self._pending[0].start <= t + 1e-9:
                push = self._pending.pop(0)
                name = "robot0_hand" if push.body == "hand" else f"robot0_fr3_{push.body}"
                body = self._mj.mj_name2id(model, self._mj.mjtObj.mjOBJ_BODY, name)
                self._active.append((body, push, self._counter, []))
                self._counter += 1

    def _write_push(self, push: Push, rows: list) -> None:
        if not rows:
            return
        t, t_sim, tau, point = zip(*rows, strict=True)
        self._write({"push": self._counter, "body": push.body, "force": list(push.force),
                     "t": list(t), "t_sim": list(t_sim), "tau": list(tau),
                     "point": point[0]})  # fmt: skip

    def late(self) -> None:
        """The server stepped without the command of a client that had been answering."""
        self._write({"late": self._prev_ms * 1e-3})

    def _write(self, row: dict) -> None:
        self._truth.write(json.dumps(row) + "\n")
        self._truth.flush()


def _watch_stdin(pusher: _Pusher, server) -> None:
    for line in sys.stdin:
        line = line.strip()
        if line:
            message = json.loads(line)
            pusher.add([Push(**p) for p in message.get("pushes", ())])
            if "payload" in message:
                pusher.set_payload(message["payload"])
    server.running = False  # the owner closed the pipe or died


def _await_command(robot_server, sock, timeout: float) -> bool:
    """Wait until the client's command for the state just sent has arrived; whether it did.

    libfranka's command carries the number of the state it answers. Commands for older
    states (a client that fell behind once) are handled here in their order, as
    franky-sim's own receive loop would, so that the fresh one is the last applied."""
    receiver = getattr(robot_server, _UDP_RECEIVER, None)
    wanted = getattr(robot_server, _MESSAGE_ID, None)
    if receiver is None or wanted is None:
        return True  # not franky-sim 1.0.4: nothing to wait on
    wanted -= 1  # franky-sim counts on after sending
    deadline = time.perf_counter() + timeout
    while True:
        left = deadline - time.perf_counter()
        if left <= 0.0 or not select.select([sock], [], [], left)[0]:
            return False
        head = sock.recv(8, socket.MSG_PEEK)
        if len(head) < 8:
            return False
        if struct.unpack("<Q", head)[0] >= wanted:
            return True
        data = receiver.receive(_COMMAND_SIZE)
        if data:
            robot_server._handle_udp_command(data)


def _serve(server, lockstep: bool, pusher: _Pusher) -> None:
    """franky-sim's ``run_forever`` paced to the wall clock, with lockstep (module docstring)."""
    (robot_server,) = server.robot_servers
    server.running = True
    next_step = time.perf_counter()
    answering = False
    while server.running:
        moving = lockstep and bool(robot_server.current_motion_id)
        sock = getattr(robot_server, _UDP_SOCKET, None) if moving else None
        if sock is None:
            answering = False
        else:
            timeout = LOCKSTEP_STALL if answering else LOCKSTEP_TIMEOUT
            try:
                arrived = _await_command(robot_server, sock, timeout)
            except OSError:  # the client went away: franky-sim's step sees to it
                arrived = False
            if answering and not arrived:
                pusher.late()
            answering = arrived
        server.run_once(realtime=False)  # franky-sim's step, without its sleep
        next_step += PERIOD
        delay = next_step - time.perf_counter()
        if delay > 0.0:
            time.sleep(delay)
        elif delay < -0.1:  # far behind (a slow machine, a stall): do not race to catch up
            next_step = time.perf_counter()


def main(argv: list[str]) -> int:
    """Serve until stdin closes or SIGTERM; see the module docstring."""
    _die_with_owner()
    from franky_sim import SimulationServer
    from franky_sim.mujoco_simulator import MujocoSimulator

    spec = json.loads(argv[0])
    with MujocoSimulator(enable_visualization=False) as sim:
        initial_q = spec.get("initial_q")
        robot = sim.add_robot() if initial_q is None else sim.add_robot(tuple(initial_q))
        _add_payload(sim, spec.get("payload", 0.0), spec.get("payload_com", (0.0, 0.0, 0.1)))
        pusher = _Pusher(sim, robot, argv[1])
        pusher.add([Push(**p) for p in spec.get("pushes", ())])
        sim.register_pre_step_callback(pusher)
        with SimulationServer(sim) as server:
            signal.signal(signal.SIGTERM, lambda *_: setattr(server, "running", False))
            threading.Thread(target=_watch_stdin, args=(pusher, server), daemon=True).start()
            print(f"READY {robot.hostname}", flush=True)
            os.dup2(os.open(os.devnull, os.O_WRONLY), 1)  # nobody reads stdout from here on
            _serve(server, spec.get("lockstep", True), pusher)
    return 0


if __name__ == "__main__":
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the owner decides when to stop (Ctrl-C)
    sys.exit(main(sys.argv[1:]))
