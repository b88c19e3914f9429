"""The robot-independent parts of the Franka adapter: push specs and truth files, the
simulator's lockstep, excitation waypoints, the torque law, the contact hand-off, and the
message when franky is missing. No robot and no simulator here (test_live_franka.py has
them)."""

from __future__ import annotations

import json
import signal
import socket
import struct
import sys
import time

import numpy as np
import pinocchio as pin
import pytest
from numpy.testing import assert_allclose

import ndo_pin
from ndo_pin.errors import InvalidInputError, MissingDependencyError
from ndo_pin.live import simprocess
from ndo_pin.live.cycle import CycleState
from ndo_pin.live.events import ContactQueue, describe
from ndo_pin.live.excitation import excitation_waypoints
from ndo_pin.live.interrupt import InterruptFlag
from ndo_pin.live.motion import Deadline, joint_waypoints, positive_seconds
from ndo_pin.live.pushes import Push, SimSpec, random_pushes, read_truth
from ndo_pin.live.torque import TorqueLaw
from ndo_pin.sim.controller import ComputedTorqueController
from ndo_pin.sim.reference import SinusoidalReference

HOME = np.array([0.0, 0.0, 0.0, -1.57, 0.0, 1.57, 0.785])


@pytest.fixture(scope="module")
def panda():
    return ndo_pin.load_model("panda_arm")


def test_spec_round_trips_through_json_and_sorts_pushes():
    pushes = random_pushes(3, start=2.0, spacing=1.0, seed=4)
    spec = SimSpec(pushes[::-1], payload=1.5, payload_com=(0, 0, 0.12), initial_q=HOME)
    again = SimSpec.from_dict(json.loads(json.dumps(spec.to_dict())))
    assert again == spec and again.lockstep
    assert SimSpec.from_dict(SimSpec(lockstep=False).to_dict()).lockstep is False
    assert [p.start for p in again.pushes] == [2.0, 3.0, 4.0]
    assert random_pushes(3, start=2.0, spacing=1.0, seed=4) == pushes
    for push in pushes:
        assert 12.0 <= np.linalg.norm(push.force) <= 25.0 and push.force[2] == 0.0
        assert 0.3 <= push.duration <= 0.5 and push.body in ("link4", "link5", "link7")


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda: Push("link9", (1, 0, 0), 0.0, 0.1), "Push.body in"),
        (lambda: Push("link5", (1, 0), 0.0, 0.1), "Push.force"),
        (lambda: Push("link5", (1, 0, 0), 0.0, 0.0), r"Push.duration > 0 \[s\], got 0.0"),
        (lambda: SimSpec(payload=-1.0), r"SimSpec.payload >= 0 \[kg\], got -1.0"),
        (lambda: SimSpec(initial_q=(0.0,) * 6), "SimSpec.initial_q"),
        (lambda: SimSpec(lockstep=1), "SimSpec.lockstep as True or False, got 1"),
        (lambda: SimSpec.from_dict({"payload": 1, "mass": 2}), r"unknown SimSpec keys \['mass'\]"),
        (lambda: SimSpec.from_dict({"pushes": [{"body": "link5"}]}), "a push as a dict with keys"),
        (lambda: random_pushes(2, start=0.0, spacing=0.4), "longest duration 0.5 s below the"),
    ],
)
def test_bad_specs_say_what_is_wrong(make, match):
    with pytest.raises(InvalidInputError, match=match):
        make()


class _Receiver:
    """franky-sim's receiver of commands, reduced to one datagram a call."""

    def __init__(self, sock):
        self.sock = sock

    def receive(self, size):
        try:
            return self.sock.recv(65536)[:size]
        except BlockingIOError:
            return None


class _RobotServer:
    """What the lockstep reads of franky-sim's robot server (its 1.0.4 attribute names)."""

    def __init__(self, sock, next_id):
        setattr(self, simprocess._UDP_RECEIVER, _Receiver(sock))
        setattr(self, simprocess._MESSAGE_ID, next_id)
        self.handled = []

    def _handle_udp_command(self, data):
        self.handled.append(struct.unpack("<Q", data[:8])[0])


def _command(message_id):
    return struct.pack("<Q", message_id).ljust(simprocess._COMMAND_SIZE, b"\0")


def test_lockstep_waits_for_the_command_of_the_state_just_sent():
    """State 5 was sent (franky-sim counts on to 6): commands 3 and 4 of a client that fell
    behind are handled in order, the wait ends at 5 and leaves it for franky-sim's step."""
    server = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    client = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        server.bind(("127.0.0.1", 0))
        server.setblocking(False)
        robot = _RobotServer(server, next_id=6)
        for message_id in (3, 4, 5):
            client.sendto(_command(message_id), server.getsockname())
        assert simprocess._await_command(robot, server, timeout=1.0) is True
        assert robot.handled == [3, 4]
        assert struct.unpack("<Q", server.recv(8, socket.MSG_PEEK))[0] == 5
        server.recv(65536)
        started = time.perf_counter()  # a silent client: the wait gives up after the timeout
        assert simprocess._await_command(robot, server, timeout=0.05) is False
        assert 0.045 <= time.perf_counter() - started < 1.0 and robot.handled == [3, 4]
    finally:
        server.close()
        client.close()


def test_truth_file_is_read_as_written_and_gives_the_torque_at_robot_times(tmp_path):
    path = tmp_path / "truth.jsonl"
    tau = [[1.0, 2.0, 0, 0, 0, 0, 0], [1.5, 2.5, 0, 0, 0, 0, 0]]
    rows = [
        {"contact": "start", "t": 0.5, "t_sim": 0.6, "ncon": 3},
        {"contact": "end", "t": 0.7, "t_sim": 0.8, "ncon": 0},
        {"late": 0.75},
        {
            "push": 0,
            "body": "link5",
            "force": [18, 0, 0],
            "t": [1.0, 1.001],
            "t_sim": [1.1, 1.101],
            "tau": tau,
        },
    ]
    path.write_text("".join(json.dumps(r) + "\n" for r in rows) + '{"push": 1, "bo')  # cut
    truth = read_truth(path)
    assert truth.contacts == ((0.5, 0.7),) and truth.late == (0.75,)
    (push,) = truth.pushes
    assert (push.body, push.start, push.end) == ("link5", 1.0, 1.001)
    expected = [[0, 0], [1, 2], [1.5, 2.5], [0, 0]]
    assert_allclose(truth.torque([0.9, 1.0, 1.001, 1.2])[:, :2], expected)
    empty = read_truth(tmp_path / "none.jsonl")
    assert empty.pushes == () and empty.contacts == () and empty.late == ()


def test_excitation_waypoints_stay_in_the_limits_off_the_floor_and_end_at_the_start(panda):
    lower, upper = np.array(panda.lowerPositionLimit), np.array(panda.upperPositionLimit)
    points = excitation_waypoints(panda, HOME, 10, fraction=0.5, seed=3)
    assert points.shape == (11, 7)
    assert_allclose(points[-1], HOME, atol=0.0)
    middle, half = (lower + upper) / 2, (upper - lower) / 2
    assert np.all(np.abs(points[:-1] - middle) <= 0.5 * half + 1e-12)
    data = panda.createData()
    for a, b in zip(np.vstack([HOME, points[:-1]]), points, strict=True):
        for s in np.linspace(0.0, 1.0, 9):
            pin.forwardKinematics(panda, data, a + s * (b - a))
            assert min(data.oMi[j].translation[2] for j in range(5, 8)) >= 0.2 - 1e-9
    assert_allclose(excitation_waypoints(panda, HOME, 10, fraction=0.5, seed=3), points)
    with pytest.raises(InvalidInputError, match="expected a start pose whose joints are 0.2 m"):
        excitation_waypoints(panda, np.zeros(7), 3)  # stretched up: the wrist on the axis
    with pytest.raises(InvalidInputError, match=r"fraction in \(0, 1\], got 1.5"):
        excitation_waypoints(panda, HOME, 3, fraction=1.5)


def test_torque_law_is_computed_torque_minus_gravity_and_the_estimate(panda):
    reference = SinusoidalReference(tuple(HOME), (0.2,) * 7, (0.5,) * 7, (0.3,) * 7)
    law = TorqueLaw(panda, reference, 2.0, kp=100.0, kd=20.0)
    controller = ComputedTorqueController(panda, 100.0, 20.0)
    rng = np.random.default_rng(0)
    q, dq, f_hat = HOME + rng.normal(0, 0.05, 7), rng.normal(0, 0.2, 7), rng.normal(0, 1, 7)
    k = law.row(0.7504)
    assert k == 750
    q_d, dq_d, ddq_d = reference.sample(np.array([0.75]))
    expected = controller.torque(q, dq, q_d[0], dq_d[0], ddq_d[0], f_hat)
    gravity = pin.computeGeneralizedGravity(panda, panda.createData(), q)
    assert_allclose(law(k, q, dq, f_hat), expected - gravity, atol=1e-10)
    plain = TorqueLaw(panda, reference, 2.0, kp=100.0, kd=20.0, compensate=False)
    assert_allclose(plain(k, q, dq, f_hat), expected + f_hat - gravity, atol=1e-10)
    assert law.row(5.0) == 2000  # holds the last row
    assert_allclose(law.start, reference.sample(np.array([0.0]))[0][0])
    with pytest.raises(InvalidInputError, match=r"duration > 0 \[s\], got -1.0"):
        TorqueLaw(panda, reference, -1.0)


def test_contact_queue_hands_events_over_in_order():
    queue = ContactQueue()
    queue.started(1.25, 3)

    class Done:
        end, joint, peak = 1.5, 3, np.array([0.0, 0.0, 0.0, -4.5])

    queue.ended(Done())
    events = queue.drain()
    assert [(e.kind, e.t, e.joint) for e in events] == [("start", 1.25, 3), ("end", 1.5, 3)]
    assert queue.drain() == [] and queue.count == 1
    names = ("j1", "j2", "j3", "j4")
    assert describe(events[0], names) == "contact at 1.250 s on j4"
    assert describe(events[1], names) == "contact ended at 1.500 s on j4 (peak -4.50 N·m)"


def test_missing_franky_says_how_to_install(monkeypatch):
    from ndo_pin.live import franka

    monkeypatch.setitem(sys.modules, "franky", None)  # import franky raises ImportError
    with pytest.raises(MissingDependencyError, match=r'pip install "ndo_pin\[franka\]"'):
        franka.Franka("127.0.0.1")


def test_a_motion_stops_at_its_deadline_unless_it_ends_itself():
    cycle = CycleState()
    hold, excite = Deadline(2.0, ends_itself=True), Deadline(None, ends_itself=False)
    for deadline in (hold, excite):
        deadline.note(cycle)  # no cycle yet: no start, no time left
        assert deadline.first_t is None and deadline.left(5.0) is None
    cycle.t, cycle.cycles = 10.0, 1
    hold.note(cycle)
    cycle.t = 11.5
    hold.note(cycle)  # the first cycle's time stays
    assert hold.first_t == 10.0 and hold.left(11.5) == pytest.approx(0.5)
    assert not hold.due(12.0, torque=False)  # a hold ends itself at 2 s
    assert hold.due(12.0, torque=True) and not hold.due(11.999, torque=True)  # complied
    assert not excite.due(1e9, torque=True)


def test_ctrl_c_only_sets_the_flag_while_caught():
    flag, before = InterruptFlag(), signal.getsignal(signal.SIGINT)
    flag.catch()
    try:
        signal.raise_signal(signal.SIGINT)  # the handler runs here, in the main thread
        assert flag.raised
    finally:
        flag.release()
    assert signal.getsignal(signal.SIGINT) is before
    flag.catch()  # a new motion starts unflagged
    flag.release()
    assert not flag.raised and signal.getsignal(signal.SIGINT) is before


def test_waypoints_and_durations_are_checked_before_franky_moves():
    with pytest.raises(InvalidInputError, match=r"waypoints of shape \(N, 7\), got \(3, 6\)"):
        joint_waypoints(np.zeros((3, 6)))
    with pytest.raises(InvalidInputError, match=r"duration > 0 \[s\], got -1.0"):
        positive_seconds("duration", -1.0)
