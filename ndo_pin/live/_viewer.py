"""Subprocess entry point of :class:`ndo_pin.live.view.LiveView`: the live page's drawing loop.

It attaches to the owner's :class:`~ndo_pin.live.slot.SharedSlot`, starts a meshcat server
(a ``Scene(live=True)``, which dies with this process), draws the robot and one arrow, prints
``web_url=...`` on stdout and then, on a fixed grid of ``1 / rate`` seconds, takes the latest
sample, places the robot at q and the arrow at the tip along the equivalent tip force of f̂
(:func:`ndo_pin.viz.forces.equivalent_tip_force`), and counts the frame in the slot. A tick
whose sample is the one already drawn draws nothing; a late tick is not made up for.

All the drawing (forward kinematics, least squares, msgpack, the server round trips) happens
here, in another process, so it never takes the control loop's GIL. It exits on SIGTERM, when
its owner dies (even by SIGKILL: the same watchdog as the meshcat server's, ``viz._serve``),
and when the slot is deleted.

Not a public command: run by ``LiveView``.
"""

from __future__ import annotations

import argparse
import signal
import sys
import time

import meshcat.commands as mc
import numpy as np
import pinocchio as pin
import umsgpack
import zmq

from ndo_pin.live.slot import SharedSlot
from ndo_pin.viz._serve import _die_with
from ndo_pin.viz.arrows import arrow_transforms, create_arrow, place_arrow
from ndo_pin.viz.camera import fit_camera
from ndo_pin.viz.forces import equivalent_tip_force
from ndo_pin.viz.geometry import VisualRobot, stick_figure
from ndo_pin.viz.live_robot import JointedRobot
from ndo_pin.viz.log_page import visual_with_locks
from ndo_pin.viz.scene import Scene

ARM_COLOR = "#3366cc"  # the bundled arm's blue, for every shape (a browser test finds it)
ARROW_COLOR = "#e6007e"  # the "with NDO" magenta of the case pages
CONTACT_COLOR = "#ff7f0e"  # a localized contact's force, as on the replay pages
_ARROW = "arrows/estimate"
_CONTACT = "arrows/contact"
_VIEW = (0.55, -1.0, 0.45)  # the camera's direction from the arm, as ``Scene.fitted_camera``


def _visual(robot: str) -> VisualRobot:
    visual = visual_with_locks(robot)
    if len(visual.visual_model.geometryObjects) == 0:  # a URDF without <visual> elements
        return VisualRobot(visual.model, stick_figure(visual.model), visual.name)
    return visual


class _Batch:
    """Several ``set_transform`` commands in flight at once, one REQ socket each.

    meshcat's server answers every command on its REP socket; sent one after another, a
    pose costs one round trip (two process switches) per node: 9 for FR3 and its arrow, the
    bottleneck on a loaded machine. Sent from 9 sockets before any reply is awaited, the
    server handles them in one wake-up. Nothing is recorded (a live pose has no page).
    """

    def __init__(self, zmq_url: str, count: int) -> None:
        context = zmq.Context.instance()
        self._sockets = [context.socket(zmq.REQ) for _ in range(count)]
        for socket in self._sockets:
            socket.setsockopt(zmq.RCVTIMEO, 10_000)
            socket.setsockopt(zmq.SNDTIMEO, 10_000)
            socket.setsockopt(zmq.LINGER, 0)
            socket.connect(zmq_url)

    def send(self, transforms: list[tuple[object, np.ndarray]]) -> None:
        """Send (meshcat node, 4×4 matrix) pairs, then wait for every acknowledgement."""
        used = self._sockets[: len(transforms)]
        for socket, (node, matrix) in zip(used, transforms, strict=True):
            data = mc.SetTransform(matrix, node.path).lower()
            socket.send_multipart([b"set_transform", data["path"].encode(), umsgpack.packb(data)])
        for socket in used:
            socket.recv()  # zmq.Again after 10 s: the server is gone, the viewer exits


def _stop(*_: object) -> None:
    raise SystemExit(0)  # unwinds the ``with Scene``: its server is stopped


def run(args: argparse.Namespace) -> int:
    visual = _visual(args.robot)
    model = visual.model
    slot = SharedSlot(model.nq, model.nv, args.slot)
    data, frame = model.createData(), model.getFrameId(args.frame)
    period = 1.0 / args.rate
    with Scene(live=True, port=args.port) as scene:
        robot = JointedRobot(scene.viewer, visual, "robot", ARM_COLOR)
        joints = robot.display(pin.neutral(model))
        create_arrow(scene.viewer, _ARROW, ARROW_COLOR)
        place_arrow(scene.viewer, _ARROW, np.zeros(3), np.zeros(3), args.scale)
        contact = None if args.contact_slot is None else SharedSlot(3, 3, args.contact_slot)
        create_arrow(scene.viewer, _CONTACT, CONTACT_COLOR)
        place_arrow(scene.viewer, _CONTACT, np.zeros(3), np.zeros(3), args.scale)
        pushed = [scene.viewer[f"{_CONTACT}/shaft"], scene.viewer[f"{_CONTACT}/head"]]
        reach = 0.6 * np.linalg.norm(joints, axis=1).max()  # where a working arm reaches
        around = np.vstack([joints, [[reach, reach, 0.0], [-reach, -reach, 0.0]]])
        scene.set_camera(*fit_camera(around, _VIEW))
        arrow = [scene.viewer[f"{_ARROW}/shaft"], scene.viewer[f"{_ARROW}/head"]]
        batch = _Batch(scene.server.zmq_url, len(robot.transforms(pin.neutral(model))) + 4)
        print(f"web_url={scene.url}", flush=True)
        drawn, tick = 0, time.monotonic()
        while slot.path.exists():
            sample = slot.read()
            if sample is not None and sample.seq != drawn:
                transforms = robot.transforms(sample.q)
                pin.framesForwardKinematics(model, data, sample.q)
                tip = data.oMf[frame].translation.copy()
                force = equivalent_tip_force(model, sample.q[None], sample.f_hat[None], args.frame)
                shaft_head = arrow_transforms(tip, force[0], args.scale)
                transforms += list(zip(arrow, shaft_head, strict=True))
                at = None if contact is None else contact.read()
                if at is not None:  # point and force of the localized contact (zero: none)
                    placed = arrow_transforms(at.q, at.f_hat, args.scale)
                    transforms += list(zip(pushed, placed, strict=True))
                batch.send(transforms)
                drawn = sample.seq
                slot.record_frame(time.monotonic(), drawn)
            tick = max(tick + period, time.monotonic())
            time.sleep(max(0.0, tick - time.monotonic()))
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--robot", required=True, help="what load_visual accepts")
    parser.add_argument("--frame", required=True, help="the frame the force is drawn at")
    parser.add_argument("--slot", required=True, help="the owner's slot file")
    parser.add_argument("--rate", type=float, default=30.0, help="drawing rate [Hz]")
    parser.add_argument("--scale", type=float, default=0.02, help="arrow length [m/N]")
    parser.add_argument("--port", type=int, default=None, help="HTTP port of the page")
    parser.add_argument("--contact-slot", default=None, help="the localized contact's slot")
    parser.add_argument("--parent", type=int, default=None, help="exit when this process dies")
    parser.add_argument("--pdeathsig", action="store_true", help="also ask Linux for SIGTERM")
    args = parser.parse_args(argv)
    if args.parent is not None:
        _die_with(args.parent, args.pdeathsig)
    signal.signal(signal.SIGTERM, _stop)
    try:
        return run(args)
    except Exception as exc:
        print(f"error={type(exc).__name__}: {exc}", flush=True)
        return 1


if __name__ == "__main__":
    sys.exit(main())
