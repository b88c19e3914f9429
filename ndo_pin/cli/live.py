"""Run the observer live on a Franka (through franky) or on franky-sim, and record the run.

--franka HOST connects to a robot; --sim starts franky-sim (a simulated FR3, in its own
process) and connects to it. --motion hold holds the current pose and watches for contacts
(tare and thresholds from --quiet seconds after the first 0.25 s, one line printed per
event as it happens); --motion excite moves through seeded waypoints within half the joint
ranges at a reduced speed, a log for identify. The model is the robot's own URDF (franky's
model_urdf, also written as robot.urdf) unless --robot is given. At the end, or on Ctrl-C
or SIGTERM, --out receives log.parquet (a JointLog: t on the robot's clock),
estimate.parquet and estimate.csv, contacts.csv (start [s], end [s], joint, peak [N·m], and
with --localize the link, point [m] and force [N] in world axes, misfit and spread [m]),
estimate.png and replay.html. --localize follows each contact on the arm's surface
(ndo_pin.contact.ContactTracker, during the event) and prints its link; --sim-pushes push at
points of the FR3's collision surface. Needs franky-control (pip install
"ndo_pin[franka]"); --sim also franky-sim.
"""

from __future__ import annotations

import argparse
import os
import shutil
import signal
import sys
import tempfile
from pathlib import Path

from ndo_pin.cli.args import fail, non_negative_float, planned_output_dir, positive_float
from ndo_pin.cli.gains import OBSERVERS, default_gain
from ndo_pin.cli.live_outputs import finish

__all__ = ["add_arguments", "run"]

EXCITE_PER_WAYPOINT = 1.5  # [s]: about what one waypoint takes at the excite speed
SIM_THRESHOLD = 1.0  # [N·m]: franky-sim's held arm creeps back after a push (docs/live.md)
SETTLE = 0.25  # [s] before the quiet window: the observer's start (5/K at K = 45), the arm's


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``python -m ndo_pin live``."""
    robot = parser.add_mutually_exclusive_group(required=True)
    robot.add_argument("--franka", metavar="HOST", help="the robot's address (FCI)")
    robot.add_argument("--sim", action="store_true", help="start franky-sim and use it")
    parser.add_argument("--robot", metavar="URDF_OR_NAME", help="default: the robot's own URDF")
    parser.add_argument("--identified", metavar="FILE", help="an identify JSON for the model")
    parser.add_argument(
        "--observer", choices=sorted(OBSERVERS), default="momentum", help="default momentum"
    )
    parser.add_argument(
        "--gain",
        type=positive_float,
        help="K [1/s] (default 45; 20 with --localize), the NDO's c (50), ω [rad/s] of smo and"
        " fdo (45), r [N·m/s] of kalman (10)",
    )
    parser.add_argument("--motion", choices=("hold", "excite"), default="hold", help="default hold")
    parser.add_argument(
        "--duration", type=positive_float, default=10.0, help="[s] of motion (default 10)"
    )
    parser.add_argument(
        "--quiet", type=positive_float, default=1.0, help="[s] contact-free at the start (1)"
    )
    parser.add_argument(
        "--threshold", type=positive_float, metavar="NM",
        help="least contact threshold [N·m] under those learned in the quiet window"
        f" (default {SIM_THRESHOLD:g} with --sim, else the detector's 0.3)",
    )  # fmt: skip
    parser.add_argument("--out", required=True, metavar="DIR", help="folder for the results")
    parser.add_argument("--no-page", action="store_true", help="skip the meshcat page")
    parser.add_argument(
        "--sim-pushes", type=int, default=0, metavar="N", help="--sim: N seeded pushes (0)"
    )
    parser.add_argument(
        "--sim-payload", type=non_negative_float, default=0.0, metavar="KG",
        help="--sim: a mass at the hand that the model does not know [kg] (0)",
    )  # fmt: skip
    parser.add_argument("--seed", type=int, default=0, help="seed of pushes and waypoints (0)")
    parser.add_argument(
        "--localize", action="store_true",
        help="--motion hold: where on the arm each contact was (link, point, force)",
    )  # fmt: skip


def _check(args: argparse.Namespace) -> Path:
    out = planned_output_dir(args.out, "--out")
    if not args.sim and (args.sim_pushes or args.sim_payload):
        fail("--sim-pushes and --sim-payload need --sim")
    if args.sim_pushes < 0:
        fail(f"--sim-pushes: expected an integer >= 0, got {args.sim_pushes}")
    if args.localize and args.motion != "hold":
        fail("--localize: needs --motion hold (it localizes the detector's contacts)")
    if args.motion == "hold" and args.quiet >= args.duration:
        fail(f"--quiet: expected less than --duration {args.duration:g} s, got {args.quiet:g}")
    if args.identified is not None and not os.path.isfile(args.identified):
        fail(f"--identified: no such file {args.identified}")
    return out


def _model(args, franka, folder: Path):
    import ndo_pin

    if args.robot is not None:
        model = ndo_pin.load_model(args.robot)
    else:  # the robot's own URDF, kept beside the results
        path = folder / "robot.urdf"
        path.write_text(franka.urdf, encoding="utf-8")
        model = ndo_pin.load_model(str(path))
    if model.nv != 7:
        fail(f"--robot: expected a model of the Franka's 7 joints, got {model.nv}")
    friction = None
    if args.identified is not None:
        from ndo_pin.identification import Identification

        found = Identification.load(args.identified, model)
        model, friction = found.model, found.friction
    return model, friction


def _on_sigterm(signum, frame) -> None:
    """SIGTERM does what Ctrl-C does (the motion stops, the results are written)."""
    handler = signal.getsignal(signal.SIGINT)
    if callable(handler):
        handler(signum, frame)
    else:
        raise KeyboardInterrupt


def run(args: argparse.Namespace) -> int:
    """Check, connect, run the motion, write what was recorded (also when interrupted)."""
    out = _check(args)
    previous = signal.signal(signal.SIGTERM, _on_sigterm)
    staging = Path(tempfile.mkdtemp(prefix=".ndo_pin-live-"))
    server = None
    try:
        if args.sim:
            server = _start_sim(args)
        return _session(args, out, staging, server)
    finally:
        signal.signal(signal.SIGTERM, previous)
        if server is not None:
            _warn_if_late(server)
            server.close()
        shutil.rmtree(staging, ignore_errors=True)


def _warn_if_late(server) -> None:
    late = server.truth().late
    if late:  # the run is not the one an unloaded machine gives (SimSpec.lockstep)
        print(
            f"warning: franky-sim stepped without this client's command {len(late)} time(s),"
            f" first at {late[0]:.3f} s (a stall of over 2 s)",
            file=sys.stderr,
            flush=True,
        )


def _start_sim(args):
    from ndo_pin.live.pushes import SimSpec
    from ndo_pin.live.simserver import SimServer

    server = SimServer(SimSpec(payload=args.sim_payload))
    server.start()
    print(f"franky-sim listening on {server.host} (process {server.pid})", flush=True)
    return server


def _session(args, out: Path, staging: Path, server) -> int:
    import ndo_pin
    from ndo_pin.errors import NdoError
    from ndo_pin.live import LiveEstimator
    from ndo_pin.live.events import ContactQueue, describe
    from ndo_pin.live.franka import Franka
    from ndo_pin.live.localizing import prepare_localizing, surfaces_for
    from ndo_pin.observers.registry import FAMILY, family_observer
    from ndo_pin.residual.detector import ContactDetector
    from ndo_pin.residual.detector_settings import TRACK
    from ndo_pin.residual.detector_step import compiled_quiet_step
    from ndo_pin.residual.thresholds import SMOOTH

    if server is not None:
        from ndo_pin.live.simserver import TORQUE_DELAY

        franka = Franka(server.host, torque_delay=TORQUE_DELAY)
    else:
        franka = Franka(args.franka)
    model, friction = _model(args, franka, staging)
    gain = default_gain(args.observer, args.gain, args.localize)
    kind = ndo_pin.MomentumObserver if args.observer == "momentum" else (
        ndo_pin.NonlinearDisturbanceObserver)  # fmt: skip
    names = tuple(model.names[1:])
    queue = ContactQueue()
    # the compiled steps first: compiling them on a fresh machine takes seconds, which must
    # not pass between reading the robot's clock for the quiet window and the hold's start
    if args.observer in FAMILY:
        observer = family_observer(args.observer, model, gain, friction)
    else:
        observer = kind(model, gain, friction=friction)
    observer.compile()
    compiled_quiet_step()
    pushing = server is not None and args.sim_pushes
    where = None  # (the model of the surfaces, its candidate points)
    if pushing or args.localize:
        try:
            where = surfaces_for(model)
        except NdoError as error:
            fail(f"--localize: the robot's surfaces: {error}" if args.localize else str(error))
    if args.localize:  # its tracker made once now: seconds the first time (fresh install)
        prepare_localizing(model)  # as LiveEstimator(localize=True) resolves it
    detector = None
    if args.motion == "hold":
        start = franka.robot.state.time.to_msec() * 1e-3 + SETTLE  # on the robot's clock
        # smoothing and tracking on even with a threshold: franky-sim's held arm creeps back
        # for about a second after a push, which the tracking follows (docs/live.md)
        detector = ContactDetector(model.nv, quiet=(start, start + args.quiet), joint_names=names,
                                   threshold=_threshold(args), smooth=SMOOTH, track=TRACK,
                                   on_start=queue.started,
                                   on_end=None if args.localize else queue.ended)  # fmt: skip
    capacity = int((args.duration + 5.0) * 1500)  # 1 kHz with room: nothing is dropped
    estimator = LiveEstimator(observer, capacity=capacity, detector=detector,
                              localize=args.localize)  # fmt: skip
    if args.localize:
        estimator.detector.on_end = queue.ended  # the localized Contact
    pushes = []  # the truth a simulation knows: what it was told to push
    if pushing:
        pushes = _schedule(server, franka, args, where)

    def show(event, _franka) -> None:
        if args.localize and event.kind == "end":  # localized here, outside the loop
            event = event._replace(contact=estimator.detector.resolve(event.contact))
        print(describe(event, names), flush=True)

    interrupted = False
    label = f"{args.motion} for {args.duration:g} s" if args.motion == "hold" else "excite"
    described = (f"momentum observer K = {gain:g}" if args.observer == "momentum" else
                 f"NDO c = {gain:g}")  # fmt: skip
    if args.observer in FAMILY:
        described = f"{type(observer).__name__} {FAMILY[args.observer][3].split()[0]} = {gain:g}"
    print(f"{label}: {described}", flush=True)
    try:
        if args.motion == "hold":
            franka.hold(estimator, args.duration, events=queue, on_contact=show)
        else:
            from ndo_pin.live.excitation import excitation_waypoints

            count = max(1, int(args.duration / EXCITE_PER_WAYPOINT))
            points = excitation_waypoints(model, franka.pose(), count, seed=args.seed)
            franka.excite(estimator, points, end=args.duration)
    except KeyboardInterrupt:
        interrupted = True
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the results are written whatever comes
    try:
        return finish(args, out, staging, model, estimator, interrupted, pushes)
    finally:
        signal.signal(signal.SIGINT, signal.default_int_handler)


def _threshold(args) -> float | None:
    return SIM_THRESHOLD if args.threshold is None and args.sim else args.threshold


def _schedule(server, franka, args, where) -> list:
    from ndo_pin.live.surface_pushes import surface_pushes, world_point

    now = franka.robot.state.time.to_msec() * 1e-3
    start = now + SETTLE + args.quiet + 1.0  # after the quiet window, on the robot's clock
    spacing = max((args.duration - args.quiet - 1.5) / max(args.sim_pushes, 1), 0.6)
    model, surfaces = where
    q = franka.pose()
    pushes = surface_pushes(args.sim_pushes, model, surfaces, q, start=start, spacing=spacing,
                            duration=(0.2, min(0.5, spacing - 0.1)), seed=args.seed)  # fmt: skip
    server.schedule(pushes)
    for push in pushes:
        force = sum(v * v for v in push.force) ** 0.5
        line = (f"  franky-sim will push {push.body} with {force:.1f} N at {push.start:.3f} s"
                f" for {push.duration:.2f} s")  # fmt: skip
        if args.localize:  # where, to compare with what is found
            x, y, z = world_point(model, surfaces, q, push)
            line += f", at ({x:.3f}, {y:.3f}, {z:.3f}) m"
        print(line, flush=True)
    return pushes
