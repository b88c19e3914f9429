"""A Franka through franky (libfranka): the live estimator in the robot's 1 kHz loop.

The only module of ndo_pin that imports franky (``pip install "ndo_pin[franka]"``; wheels
for CPython 3.10–3.13 on Linux x86_64), and only when a :class:`Franka` is made.

Every mode registers one callback (``ndo_pin.live.cycle``) on a franky motion; franky
calls it at every cycle (franky 2.0: from a relay thread fed by a queue from its control
thread, dropping what a starved relay cannot take: ``LiveResult.missed``), and it hands
``state.time`` (the robot's clock, ms), ``state.q``, ``state.dq`` and ``state.tau_J``
(gravity included) to ``estimator.step`` (a ``LiveEstimator``) without a copy of its own
(docs/live.md, "What runs in the callback"). Modes:

* :meth:`Franka.hold`: a ``JointWaypointMotion`` holding the current pose for a while;
* :meth:`Franka.excite`: a ``JointWaypointMotion`` through given waypoints
  (``ndo_pin.live.excitation``) at a reduced ``relative_dynamics_factor``; the log is what
  ``identify`` takes;
* :meth:`Franka.track`: torque control, ``SimpleTorqueMotion`` (watchdog 0.05 s), the
  command of a ``TorqueLaw`` (computed torque minus f̂ minus the model's gravity, since
  the robot adds its own) set at every cycle from the callback.

A ``detector`` (``ContactDetector``) is updated after each step in the callback; its
events (its callbacks being a ``ContactQueue``'s ``started``/``ended``) reach
``on_contact(event, franka)`` in the calling thread, which waits on the motion in 5 ms
slices; there it may call :meth:`Franka.stop` or :meth:`Franka.comply`. Ctrl-C stops the
motion before the ``KeyboardInterrupt`` goes on, so the estimator holds everything seen.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ndo_pin.errors import InvalidInputError, MissingDependencyError
from ndo_pin.live.cycle import CycleProbe, CycleState, make_callbacks
from ndo_pin.live.events import ContactEvent, ContactQueue, deliver
from ndo_pin.live.interrupt import InterruptFlag
from ndo_pin.live.motion import (
    Deadline,
    FrankaError,
    MotionReport,
    PlannerFailed,
    joint_waypoints,
    positive_seconds,
)
from ndo_pin.live.torque import TorqueLaw

__all__ = ["INSTALL", "POLL", "Franka", "FrankaError", "MotionReport"]

INSTALL = 'pip install "ndo_pin[franka]"'
POLL = 0.005  # [s]: how often the waiting thread looks at events and deadlines
WATCHDOG = 0.05  # [s]: SimpleTorqueMotion stops if no torque arrives for this long


def _franky():
    try:
        import franky
    except ImportError as exc:
        raise MissingDependencyError(
            f"the Franka adapter needs franky-control (Linux x86_64, CPython 3.10-3.13): {INSTALL}"
        ) from exc
    return franky


class Franka:
    """A Franka arm (or franky-sim) driven through franky (module docstring).

    Args:
        host: the robot's address (FCI), or a ``SimServer``'s ``host``.
        realtime: require a real-time kernel (``RealtimeConfig.Enforce``, as a real arm
            should have); ``False`` runs anywhere (``RealtimeConfig.Ignore``).
        relative_dynamics_factor: the robot's global scale of franky's velocity,
            acceleration and jerk limits; each motion's own factor multiplies it.
        torque_delay: cycles by which the reported ``tau_J`` lags the torque applied from
            the state's instant on: 0 for a Franka, 1 for franky-sim
            (``ndo_pin.live.simserver.TORQUE_DELAY``; ``ndo_pin.live.cycle``).

    Raises:
        MissingDependencyError: franky is not installed.
        FrankaError: the robot cannot be reached.
    """

    def __init__(
        self,
        host: str,
        *,
        realtime: bool = False,
        relative_dynamics_factor: float = 1.0,
        torque_delay: int = 0,
    ) -> None:
        if torque_delay not in (0, 1):
            raise InvalidInputError(f"expected torque_delay 0 or 1 [cycles], got {torque_delay!r}")
        self.torque_delay = torque_delay
        franky = self._franky = _franky()
        config = franky.RealtimeConfig.Enforce if realtime else franky.RealtimeConfig.Ignore
        try:
            self.robot = franky.Robot(str(host), realtime_config=config)
            self.robot.relative_dynamics_factor = float(relative_dynamics_factor)
        except Exception as exc:  # franky's NetworkException, IncompatibleVersionException...
            raise FrankaError(f"cannot connect to the Franka at {host}: {exc}") from exc
        self._cycle = CycleState()
        self._stopped, self._stopping, self._torque = "finished", False, False
        self._preempting = False
        self._interrupt = InterruptFlag()
        self._motion = None
        self._mode = ""

    @property
    def urdf(self) -> str:
        """The robot's own URDF (``model_urdf``), for ``ndo_pin.load_model``."""
        return self.robot.model_urdf

    def pose(self) -> np.ndarray:
        """The joint positions now [rad], (7,)."""
        return np.array(self.robot.current_joint_positions, dtype=float)

    # -- modes ---------------------------------------------------------------------------
    def hold(self, estimator: Any, duration: float, **options: Any) -> MotionReport:
        """Hold the current pose for ``duration`` [s], estimating at every cycle.

        Args:
            estimator: a ``LiveEstimator`` (or anything with ``step`` and ``running``).
            duration: [s], > 0.
            **options: ``detector``, ``events`` (a ``ContactQueue``), ``on_contact``
                (:meth:`_run`).
        """
        franky = self._franky
        duration = positive_seconds("duration", duration)
        pose = self.pose()

        def holding(seconds: float):
            hold_for = franky.Duration(max(round(seconds * 1e3), 1))
            return franky.JointWaypointMotion(
                [franky.JointWaypoint(pose, hold_target_duration=hold_for)]
            )

        return self._run("hold", holding(duration), estimator, end=duration, restart=holding,
                         ends_itself=True, **options)  # fmt: skip

    def excite(
        self,
        estimator: Any,
        waypoints: ArrayLike,
        *,
        relative_dynamics_factor: float = 0.5,
        **options: Any,
    ) -> MotionReport:
        """Move through ``waypoints`` (N, 7) [rad] (stopping at each), estimating and recording.

        ``relative_dynamics_factor`` scales franky's velocity, acceleration and jerk limits.
        """
        franky = self._franky
        points = joint_waypoints(waypoints)
        factor = franky.RelativeDynamicsFactor(float(relative_dynamics_factor))
        motion = franky.JointWaypointMotion(
            [franky.JointWaypoint(p) for p in points], relative_dynamics_factor=factor
        )
        return self._run("excite", motion, estimator, **options)

    def track(self, estimator: Any, law: TorqueLaw, **options: Any) -> MotionReport:
        """Move to ``law.start``, then run ``law`` in torque control for ``law.duration``."""
        franky = self._franky
        if not isinstance(law, TorqueLaw):
            raise InvalidInputError(f"expected law as a TorqueLaw, got {type(law).__name__}")
        self.robot.move(franky.JointMotion(law.start))  # position control, not recorded
        motion = franky.SimpleTorqueMotion(signal_timeout=WATCHDOG)
        return self._run("track", motion, estimator, law=law, end=law.duration, **options)

    # -- reactions -----------------------------------------------------------------------
    def stop(self, reason: str = "stopped") -> None:
        """Stop the running motion (from the waiting thread, e.g. inside ``on_contact``)."""
        if self._motion is None or self._stopping:
            return
        self._stopping = True
        if self._stopped == "finished":
            self._stopped = reason
        franky = self._franky
        stop = franky.TorqueStopMotion() if self._torque else franky.JointStopMotion()
        self._replace(stop)

    def comply(self, stiffness: float | ArrayLike = 20.0) -> None:
        """Switch to a soft joint impedance about the current pose [N·m/rad] and keep
        estimating until the motion's deadline (or for good: :meth:`stop` ends it)."""
        if self._motion is None or self._stopping or self._stopped != "finished":
            return
        self._stopped, self._torque = "complied", True
        franky = self._franky
        gains = np.broadcast_to(np.asarray(stiffness, dtype=float), (7,)).copy()
        self._replace(franky.JointImpedanceMotion(self.pose(), stiffness=gains))

    def _replace(self, motion) -> None:
        """Run ``motion`` instead of the current one, still estimating (not commanding)."""
        motion.register_callback(self._estimate)
        try:
            self.robot.move(motion, asynchronous=True)  # same control type: a seamless switch
        except self._franky.InvalidMotionTypeException:  # another control type: preempt first
            self._preempting = True
            try:
                self.robot.stop()
                self._join(1.0)
            finally:
                self._preempting = False
            self.robot.move(motion, asynchronous=True)

    # -- the loop --------------------------------------------------------------------------
    def _run(
        self,
        mode: str,
        motion,
        estimator: Any,
        *,
        law: TorqueLaw | None = None,
        end: float | None = None,
        detector: Any = None,
        probe: CycleProbe | None = None,
        events: ContactQueue | None = None,
        on_contact: Callable[[ContactEvent, Franka], None] | None = None,
        restart: Callable[[float], Any] | None = None,
        ends_itself: bool = False,
    ) -> MotionReport:
        """Run ``motion`` with the estimator in its callback, wait in ``POLL`` slices.

        ``detector.update(t, f_hat)`` (a ``ContactDetector``) runs after each step; a
        ``probe`` (``CycleProbe``) times each cycle's parts (``ndo_pin.live.cycle``);
        ``on_contact(event, franka)`` gets each event of ``events`` in this thread.
        ``end`` and ``ends_itself``: when the motion is stopped (``Deadline``). If franky's
        trajectory planner fails (it did, rarely, in a long hold on franky-sim: Ruckig's
        error -111 with the chattering joint 7), ``restart(seconds left)`` gives the motion
        that goes on, with the same callback: a few cycles are missing from the log.
        """
        self._mode, self._motion, self._stopped = mode, motion, "finished"
        self._stopping, self._torque = False, law is not None
        cycle = self._cycle = CycleState()
        torque_motion = motion if law is not None else None
        self._estimate, command = make_callbacks(cycle, estimator, detector, law, torque_motion,
                                                 probe, self.torque_delay)  # fmt: skip
        motion.register_callback(self._estimate if command is None else command)
        started = time.perf_counter()
        deadline = Deadline(end, ends_itself)
        self._interrupt.catch()  # Ctrl-C only sets a flag (franky would stop the robot itself)
        with estimator.running():
            self.robot.move(motion, asynchronous=True)
            try:
                while True:
                    try:
                        if self._join(POLL):
                            break
                    except PlannerFailed as failed:
                        left = deadline.left(cycle.t)
                        if restart is None or left is None or self._stopping:
                            raise FrankaError(f"the {mode} motion failed: {failed}") from None
                        if left <= 0.0:
                            break
                        self._motion = restart(left)
                        self._motion.register_callback(self._estimate)
                        self.robot.move(self._motion, asynchronous=True)
                        continue
                    if self._interrupt.raised:
                        raise KeyboardInterrupt
                    deliver(events, on_contact, self)
                    if cycle.error is not None:
                        self.stop()
                    deadline.note(cycle)
                    if deadline.due(cycle.t, self._torque):
                        self.stop("finished")
            except KeyboardInterrupt:
                self._stopped, self._stopping = "interrupted", True
                self.robot.stop()  # preempts the motion: the join below expects it
                self._join(1.0)
                raise
            finally:
                self._interrupt.release()
                deliver(events, on_contact, self)
                self._motion = None
        if self._interrupt.raised and self._stopped != "interrupted":
            raise KeyboardInterrupt  # it came as the motion ended
        if cycle.error is not None:
            raise cycle.error
        return MotionReport(mode, cycle.cycles, time.perf_counter() - started, self._stopped)

    def _join(self, timeout: float) -> bool:
        """Whether the motion is over (finished, or preempted after a stop we asked for)."""
        franky = self._franky
        try:
            return bool(self.robot.join_motion(timeout=timeout))
        except (franky.ControlException, franky.TorqueSignalTimeoutException) as exc:
            if self._stopping or self._preempting or self._cycle.error is not None:
                return True  # the preemption we asked for
            raise FrankaError(f"the Franka stopped the {self._mode} motion: {exc}") from exc
        except RuntimeError as exc:  # franky's trajectory planner (Ruckig)
            if self._stopping or self._preempting:
                return True
            raise PlannerFailed(str(exc)) from exc
