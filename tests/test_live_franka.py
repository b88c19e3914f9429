"""The Franka adapter end to end against franky-sim: excite → identify → watch seeded pushes.

One franky-sim server (its own process, killed whatever happens) and one franky connection
serve the whole module, in file order. franky-sim RUNS IN REAL TIME OR SLOWER: 1 kHz paced
to the wall clock and in lockstep with the client (``SimSpec.lockstep``), which costs about
1.8 ms of wall time per 1 ms step on this machine, so the motions below (about 12 s of
excitation, 40 s of watched hold, 2 × 3 s of reactions, 3 s of bench: robot time) take
about two and a half minutes with the server's start-up. Lockstep makes the results the
machine's load does not change (the same to three decimals with two busy cores beside).
Torque control (the paper's experiment) is tested in test_live_paper.py.
The truth is what the server's pre-step callback applied (Jᵀ F per step, on the robot's
clock), so nothing here is tuned on the estimate it checks.
"""

from __future__ import annotations

import numpy as np
import pytest

franky = pytest.importorskip(
    "franky", reason="franky-control has wheels for CPython 3.10-3.13 on Linux x86_64 only"
)
pytest.importorskip("franky_sim", reason="franky-sim is not installed (the test extra has it)")

import ndo_pin  # noqa: E402
from ndo_pin.live import LiveEstimator  # noqa: E402
from ndo_pin.live.events import ContactQueue  # noqa: E402
from ndo_pin.live.excitation import excitation_waypoints  # noqa: E402
from ndo_pin.live.franka import Franka  # noqa: E402
from ndo_pin.live.pushes import SimSpec, random_pushes  # noqa: E402
from ndo_pin.live.simserver import TORQUE_DELAY, SimServer  # noqa: E402
from ndo_pin.residual.detector import MIN_DURATION, ContactDetector  # noqa: E402
from ndo_pin.residual.detector_settings import TRACK  # noqa: E402
from ndo_pin.residual.thresholds import SMOOTH  # noqa: E402

K = 100.0  # momentum observer gain [1/s]: a 2 N·m step crosses 1 N·m in 7 ms
# [N·m]: the floor under the learned thresholds. After a push, MuJoCo's soft dry friction lets
# the held arm creep back for about a second, which the identified smooth Coulomb law does not
# follow: at the default 0.3 N·m that drift alone raised an event (a second after a push).
THRESHOLD = 1.0
# [s] held, [s] of settling from the motion before, [s] quiet, pushes of 0.3-0.5 s every 3.6 s
HOLD, SETTLE, QUIET, PUSHES, SPACING = 40.0, 1.0, 1.0, 10, 3.6
LOADED = 0.2  # [N·m]: a joint the push's Jᵀ F loads at least this much
BODY_JOINTS = {f"link{i}": i for i in range(1, 8)} | {"hand": 7}  # joints that move a body


@pytest.fixture(scope="module")
def sim(tmp_path_factory):
    truth = tmp_path_factory.mktemp("franky-sim") / "truth.jsonl"
    with SimServer(SimSpec(), truth=truth) as server:
        yield server


@pytest.fixture(scope="module")
def franka(sim):
    return Franka(sim.host, torque_delay=TORQUE_DELAY)


@pytest.fixture(scope="module")
def nominal(franka, tmp_path_factory):
    path = tmp_path_factory.mktemp("urdf") / "fr3.urdf"
    path.write_text(franka.urdf, encoding="utf-8")  # the robot's own URDF, as the CLI loads it
    return ndo_pin.load_model(str(path))


@pytest.fixture(scope="module")
def identified(franka, nominal, sim):
    """Excite (about 12 s of robot time) and identify on the log as it is."""
    points = excitation_waypoints(nominal, franka.pose(), 8, fraction=0.5, seed=1)
    estimator = LiveEstimator(ndo_pin.MomentumObserver(nominal, K), capacity=60_000)
    report = franka.excite(estimator, points, relative_dynamics_factor=0.5)
    log = estimator.finish().log
    assert report.stopped == "finished" and report.cycles == len(log)
    steps = np.diff(log.t)
    # in lockstep no cycle is lost, however loaded the machine (``SimSpec.lockstep``)
    np.testing.assert_allclose(steps, 1e-3, atol=1e-9)
    assert sim.truth().contacts == ()  # the excitation stayed off the floor and itself
    assert sim.truth().late == ()  # and the server never stepped without the command
    return ndo_pin.identify(nominal, log)


def test_identify_takes_the_excitation_log_and_explains_the_simulated_arm(identified):
    report = identified.report
    fit, nominal = np.array(report.rms_fit), np.array(report.rms_fit_nominal)
    print("identify RMS [N·m] URDF", nominal.round(3), "identified", fit.round(3))
    assert np.all(fit < 0.5 * nominal + 0.02)  # joint damping, armature, dry friction, hand
    assert fit.max() < 0.3


@pytest.fixture(scope="module")
def watched(franka, sim, identified):
    """36 s of holding (robot time) with 10 seeded pushes, the identified model live."""
    model = identified.model
    names = tuple(model.names[1:])
    queue = ContactQueue()
    now = franka.robot.state.time.to_msec() * 1e-3
    quiet = (now + SETTLE, now + SETTLE + QUIET)  # the arm settles after the excitation
    detector = ContactDetector(model.nv, quiet=quiet, threshold=THRESHOLD, joint_names=names,
                               smooth=SMOOTH, track=TRACK, on_start=queue.started,
                               on_end=queue.ended)  # fmt: skip  # as live does (docs/live.md)
    observer = ndo_pin.MomentumObserver(model, K, friction=identified.friction)
    estimator = LiveEstimator(observer, capacity=60_000, detector=detector, timed=True)
    pushes = random_pushes(PUSHES, start=now + SETTLE + QUIET + 0.5, spacing=SPACING, seed=7)
    sim.schedule(pushes)
    seen = []
    report = franka.hold(estimator, HOLD, events=queue,
                         on_contact=lambda event, _: seen.append(event))  # fmt: skip
    result = estimator.finish()
    truth = [p for p in sim.truth().pushes if p.start >= now]
    return report, result, result.contacts, seen, truth, detector


def test_every_push_is_reported_once_on_a_loaded_joint_within_20_ms(watched):
    report, result, contacts, seen, truth, detector = watched
    limits = f"thresholds {detector.thresholds.round(2)}, tare {detector.tare.round(2)}"
    assert report.stopped == "finished" and report.cycles == len(result.log)
    assert len(truth) == PUSHES
    strong = [p for p in truth if np.abs(p.tau).max() > 2.0]
    assert len(strong) >= PUSHES - 2  # the seeded pushes are mostly well above 2 N·m
    delays = []
    for push in strong:
        found = [c for c in contacts if push.start - 0.01 <= c.start <= push.end]
        load = np.abs(push.tau.mean(axis=0))
        assert len(found) == 1, (
            f"push on {push.body} at {push.start:.3f} s, |Jᵀ F| {load.round(2)}: {found}; {limits}"
        )
        (contact,) = found
        delay = contact.start + MIN_DURATION - push.start  # reported once confirmed
        delays.append(delay)
        assert delay <= 0.020, f"{push.body} at {push.start:.3f} s, {load.round(2)}; {limits}"
        assert load[contact.joint] >= LOADED and contact.joint < BODY_JOINTS[push.body]
    print("report delays [ms]", np.round(np.array(delays) * 1e3, 1))
    # each start reached the waiting thread, in order, and nothing else started
    starts = [e.t for e in seen if e.kind == "start"]
    assert starts == [c.start for c in contacts]


def test_no_event_without_a_push_over_30_s_of_holding(watched):
    _, result, contacts, _, truth, _ = watched
    t = result.log.t
    pushed = np.zeros(len(t), bool)
    for push in truth:
        pushed |= (t >= push.start) & (t <= push.end + 0.3)  # the arm settles after a push
    assert np.count_nonzero(~pushed[t > t[0] + SETTLE + QUIET]) * 1e-3 >= 30.0
    print("events [s]", [(round(c.start, 3), round(c.end, 3), c.joint) for c in contacts])
    outside = [c for c in contacts if not any(p.start - 0.01 <= c.start <= p.end for p in truth)]
    assert outside == []


def _push_errors(t, f_hat, truth):
    """‖mean(f̂ − tare) − mean(Jᵀ F)‖ / ‖mean(Jᵀ F)‖ per push, over its last 80 %."""
    errors = []
    for push in truth:
        before = (t > push.start - 0.3) & (t < push.start - 0.01)
        tare = f_hat[before].mean(axis=0)
        inside = (t >= push.start + 0.2 * (push.end - push.start)) & (t <= push.end)
        applied = push.tau[np.searchsorted(push.t, t[inside]).clip(0, len(push.t) - 1)]
        error = (f_hat[inside] - tare).mean(axis=0) - applied.mean(axis=0)
        errors.append(np.linalg.norm(error) / np.linalg.norm(applied.mean(axis=0)))
    return np.array(errors)


def test_pushes_are_estimated_within_20_percent_of_the_applied_torque(watched, nominal):
    _, result, _, _, truth, _ = watched
    log = result.log
    after = _push_errors(log.t, result.estimate.f_hat, truth)
    # the same log through the nominal URDF, offline (equal to a live run of it: livecore)
    before = _push_errors(log.t, ndo_pin.estimate(ndo_pin.MomentumObserver(nominal, K), log).f_hat,
                          truth)  # fmt: skip
    print("push errors, URDF tared", before.round(3), "identified", after.round(3))
    assert np.all(after <= 0.20)
    timing = result.timing
    print(f"step cost p50 {timing.p50 * 1e6:.1f} µs, p99 {timing.p99 * 1e6:.1f} µs")


def test_bench_section_times_every_cycle_of_the_callback(franka):
    """The bench's live section on this connection, 2 s + 1 s of robot time (no timing is
    asserted: speed claims come from ``python -m ndo_pin bench`` only)."""
    from ndo_pin.bench.live import bench_live, format_live

    bench = bench_live(2.0, bare=1.0, franka=franka)
    assert bench.cycles >= 1990 and bench.bare_cycles >= 990 and bench.lost <= bench.cycles
    assert list(bench.parts) == ["read", "step", "detect", "total"]
    p50, p99, top = bench.parts["total"]
    assert 0.0 < p50 <= p99 <= top
    read, step, detect = (bench.parts[name][0] for name in ("read", "step", "detect"))
    assert 0.0 < max(read, step, detect) <= top  # parts of the whole callback
    assert 0.0 < bench.warm[0] <= bench.warm[1] <= bench.warm[2]
    table = format_live(bench)
    assert table.count("\n") == 8 and "whole callback" in table and "bare state read" in table
    assert "warm loop" in table


def test_rows_aligned_with_franky_sims_late_torque_keep_joint_7_quiet(watched, identified):
    """franky-sim reports the torque of the step that ended (torque_delay=1): with the rows
    aligned, the chatter of its joint-7 position hold does not reach f̂; one row off, it does."""
    _, result, _, _, _, _ = watched
    log = result.log
    t = log.t
    quiet = (t > t[0] + SETTLE) & (t < t[0] + SETTLE + QUIET)
    late = np.vstack([log.tau[:1], log.tau[:-1]])  # what torque_delay=0 would have logged
    shifted = ndo_pin.JointLog(t=t, q=log.q, dq=log.dq, tau=late, joint_names=log.joint_names)
    observer = ndo_pin.MomentumObserver(identified.model, K, friction=identified.friction)
    off = ndo_pin.estimate(observer, shifted).f_hat
    aligned, misaligned = result.estimate.f_hat[quiet, 6].std(), off[quiet, 6].std()
    print(
        f"joint 7 f̂ std over the quiet second: aligned {aligned:.4f}, one row off"
        f" {misaligned:.4f} N·m"
    )
    assert aligned < 0.05 < 0.2 < misaligned


@pytest.mark.parametrize("reaction", ["stop", "comply"])
def test_a_contact_can_stop_the_motion_or_make_the_arm_compliant(franka, sim, identified, reaction):
    """A 3 s hold (robot time) pushed after 1.5 s; on_contact reacts in the waiting thread."""
    model = identified.model
    queue = ContactQueue()
    now = franka.robot.state.time.to_msec() * 1e-3
    detector = ContactDetector(model.nv, quiet=(now + SETTLE, now + SETTLE + 0.4),
                               threshold=THRESHOLD, smooth=SMOOTH, track=TRACK,
                               on_start=queue.started, on_end=queue.ended)  # fmt: skip
    observer = ndo_pin.MomentumObserver(model, K, friction=identified.friction)
    estimator = LiveEstimator(observer, capacity=10_000, detector=detector)
    sim.schedule(random_pushes(1, start=now + 1.5, force=(20.0, 20.0), bodies=("link7",),
                               seed=3))  # fmt: skip
    home = franka.pose()

    def react(event, arm):
        if event.kind == "start":
            arm.stop() if reaction == "stop" else arm.comply(30.0)

    report = franka.hold(estimator, 3.0, events=queue, on_contact=react)
    result = estimator.finish()
    assert len(result.contacts) >= 1 and result.contacts[0].start < now + 1.55
    if reaction == "stop":
        assert report.stopped == "stopped" and result.log.t[-1] < now + 2.0
    else:  # soft: the push moved the arm, and the estimator kept going to the deadline
        assert report.stopped == "complied" and result.log.t[-1] > now + 2.9
        assert np.max(np.abs(result.log.q - home)) > 0.01
        franka.robot.move(franky.JointMotion(home))  # back for the next test
