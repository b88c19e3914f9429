"""``LiveEstimator``: an observer, a contact detector and a recorder, one sample at a time.

Timing convention (the one of a ``JointLog`` row and of ``ndo_pin.estimate``): ``step(t, q,
dq, tau)`` takes the state measured at t and the torque applied from t on, held until the
next sample. The update at row k therefore uses tau of row k−1 over dt = t_k − t_k−1, and
the estimate it returns is the one at t_k, from samples ≤ k. The first row only primes the
observer (its estimate is the initial zeros, as offline).

Time stamps are float seconds, or integer nanoseconds (a Python or NumPy integer) as
``JointLog.from_stamps`` reads them: t = (t_ns − t0_ns)/1e9 with t0_ns the first stamp
(``start_ns``). Either way dt is the difference of the stored float stamps, so the live dt
and the offline ``np.diff(log.t)`` are the same bits, and ``ndo_pin.estimate`` on the
result's log gives the live estimate (tested to 1e-12 N·m for the NDO, the momentum observer
and the DOB, with friction too).

Steady state: inputs are copied into the recorder's preallocated rows (``ring``), the
observer runs its unchecked fast path on them (``SampledObserver.update_unchecked``), the
estimate goes into one preallocated array that ``step`` returns as a read-only view; the
only allocations are the small temporaries of NumPy and Pinocchio calls, freed before
``step`` returns (tests/test_live_estimator.py measures it with tracemalloc). Run the loop
inside ``with est.running():`` to keep the garbage collector off (``gc_hold``).
"""

from __future__ import annotations

import math
import time
import warnings
from collections.abc import Callable, Iterator
from contextlib import contextmanager

import numpy as np
from numpy.typing import ArrayLike

from ndo_pin.errors import InvalidInputError, NdoWarning
from ndo_pin.estimation.result import Estimate, observer_settings
from ndo_pin.live.cost import StepTiming
from ndo_pin.live.gc_hold import gc_held
from ndo_pin.live.localizing import localizing
from ndo_pin.live.result import LiveResult, StreamingDetector
from ndo_pin.live.ring import RingRecorder
from ndo_pin.live.samples import copy_into, refuse_non_finite
from ndo_pin.live.velocity import CausalVelocityFilter
from ndo_pin.logs.joint_log import JointLog
from ndo_pin.logs.model_order import model_joint_names
from ndo_pin.observers.base import DisturbanceObserver
from ndo_pin.residual.contacts import Contact

__all__ = ["LiveEstimator"]

_FLOAT64 = np.dtype(np.float64)


class LiveEstimator:
    """An observer run sample by sample in a control loop, recorded in preallocated rows.

    Args:
        observer: any ``DisturbanceObserver``; it is reset at the first sample, as
            ``ndo_pin.estimate`` does, so pass one that no other loop uses. Its model must
            have nq = nv (revolute and prismatic joints, as every arm's).
        capacity: rows the recorder keeps [samples] (``ring``): when full, the oldest row is
            overwritten and counted in ``LiveResult.dropped``; nothing stops or raises.
        detector: an online contact detector (``StreamingDetector``), or ``None``.
        velocity_filter: a ``CausalVelocityFilter`` the observer's q̇ goes through, or ``None``.
        on_contact: called as ``on_contact(code, t)`` when the detector's ``update``
            returns a nonzero code at t [s] (``ContactDetector``'s ``STARTED`` or ``ENDED``;
            the detector's ``on_start``/``on_end`` give the joint and the ``Contact``). It runs
            in the loop's thread, inside ``step``: keep it short, never block or print.
        timed: measure each step's cost into ``LiveResult.timing``.
        localize: True (the model's surfaces) or ``ContactSurfaces``: the detector's events
            localized (``ndo_pin.live.localizing``; ``detector.on_end`` gives them).

    Raises:
        InvalidInputError: an object that is not an observer, a model with nq ≠ nv, a
            detector without ``update``/``finish``, a capacity < 2.
    """

    def __init__(
        self,
        observer: DisturbanceObserver,
        *,
        capacity: int,
        detector: StreamingDetector | None = None,
        velocity_filter: CausalVelocityFilter | None = None,
        on_contact: Callable[[int, float], None] | None = None,
        timed: bool = False,
        localize: bool | object = False,
    ) -> None:
        if not isinstance(observer, DisturbanceObserver):
            raise InvalidInputError("expected an observer with model, estimate, update and"
                                    f" reset, got {observer!r:.80}")  # fmt: skip
        model = observer.model
        if model.nq != model.nv:
            raise InvalidInputError(
                f"expected a model with nq = nv, got nq = {model.nq}, nv = {model.nv}"
                " (continuous joints): the live estimator records one position per joint"
            )
        if detector is not None and not isinstance(detector, StreamingDetector):
            raise InvalidInputError(
                "expected a detector with update(t, f_hat), finish(t) and events (a"
                f" ContactDetector), got {detector!r:.80}"
            )
        if velocity_filter is not None and not isinstance(velocity_filter, CausalVelocityFilter):
            raise InvalidInputError("expected velocity_filter as a CausalVelocityFilter,"
                                    f" got {velocity_filter!r:.80}")  # fmt: skip
        if on_contact is not None and not callable(on_contact):
            raise InvalidInputError(f"expected on_contact as a callable, got {on_contact!r:.80}")
        self._observer, self._nq, self._nv = observer, model.nq, model.nv
        self._names = model_joint_names(model)
        self._update = getattr(observer, "update_unchecked", observer.update)
        compile_step = getattr(observer, "compile", None)
        if callable(compile_step):  # the compiled update, loaded now rather than in the loop
            compile_step()
        self._detector, self._filter, self._on_contact = detector, velocity_filter, on_contact
        if velocity_filter is not None:
            velocity_filter.reset(model.nq, model.nv)
        self._timed = bool(timed)
        self.ring = RingRecorder(
            capacity, model.nq, model.nv, measured=velocity_filter is not None, timed=self._timed
        )
        if localize is not False:  # the detector wrapped (ndo_pin.live.localizing)
            self._detector = localizing(detector, model, self.ring, localize)
        self._out = np.zeros(self._nv)
        self._view = self._out.view()
        self._view.flags.writeable = False
        self._ones = np.ones(self._nq + 2 * self._nv)
        self._ns: bool | None = None  # the stamps' kind, fixed by the first sample
        self._floats = False
        self._t0_ns, self._last = 0, -math.inf
        self._finished = False

    @property
    def observer(self) -> DisturbanceObserver:
        """The observer (updated in place by ``step``)."""
        return self._observer

    @property
    def detector(self) -> StreamingDetector | None:
        """The detector fed (with ``localize``, a ``LocalizingDetector`` around the given)."""
        return self._detector

    @property
    def count(self) -> int:
        """Samples accepted so far (including any the recorder dropped)."""
        return self.ring.count

    @contextmanager
    def running(self) -> Iterator[LiveEstimator]:
        """``with est.running():`` the garbage collector is off (and the heap frozen) for
        the block, restored after it, also on an exception (``ndo_pin.live.gc_hold``)."""
        with gc_held():
            yield self

    def _seconds(self, t: object) -> float:
        if self._finished:
            raise InvalidInputError("expected step() before finish(), got a sample after it")
        kind = type(t)
        ns = (kind is int or isinstance(t, np.integer)) and kind is not bool
        if not ns and not (kind is float or isinstance(t, np.floating)):
            raise InvalidInputError(
                f"expected t as float seconds or integer nanoseconds, got {t!r:.80}"
            )
        if self.ring.count == 0:  # fixed by the first ACCEPTED sample
            self._ns, self._t0_ns = ns, int(t) if ns else 0
            self._floats = not ns
        elif ns is not self._ns:
            unit = "integer nanoseconds" if self._ns else "float seconds"
            raise InvalidInputError(f"expected t in {unit} as the first sample's, got {t!r:.80}")
        seconds = (int(t) - self._t0_ns) / 1e9 if ns else float(t)
        if not seconds > self._last:  # also refuses NaN
            raise InvalidInputError(
                f"expected t after the previous sample's {self._last!r} s, got {seconds!r} s"
                " (stamps must increase strictly); the sample was refused"
            )
        return seconds

    def step(self, t: float | int, q: ArrayLike, dq: ArrayLike, tau: ArrayLike) -> np.ndarray:
        """Take one sample (a ``JointLog`` row) and return the estimate at it.

        Args:
            t: the robot's time stamp, float [s] or integer [ns] (module docstring).
            q: positions [rad or m], (nq,); dq: measured velocities [rad/s], (nv,).
            tau: the torque applied from t on [N·m], (nv,), held until the next sample.

        Returns:
            The estimate of f_dis at t [N·m], (nv,): a read-only view of a preallocated
            array that the next ``step`` overwrites (copy it to keep it).

        Raises:
            InvalidInputError: a stamp not after the previous one, wrong shapes, non-finite
                values, or what the observer refuses; the estimator is then unchanged (a
                velocity filter has seen the sample's q and q̇).
        """
        start = time.perf_counter_ns() if self._timed else 0
        ring = self.ring
        # The steady state: float stamps after the last one (finish() sets _last to +inf,
        # so a sample after it takes the checked path and is refused there).
        if type(t) is float and self._floats and t > self._last:
            seconds = t
        else:
            seconds = self._seconds(t)
        i = ring.count % ring.capacity
        q_row, dq_row, tau_row = ring.q[i], ring.dq[i], ring.tau[i]
        measured = dq_row if self._filter is None else ring.dq_measured[i]
        if (
            type(q) is type(dq) is type(tau) is np.ndarray
            and q.dtype is dq.dtype is tau.dtype is _FLOAT64
            and q.shape == q_row.shape
            and dq.shape == tau.shape == tau_row.shape
        ):
            np.copyto(q_row, q)
            np.copyto(measured, dq)
            np.copyto(tau_row, tau)
        else:
            copy_into("q", q_row, q)
            copy_into("dq", measured, dq)
            copy_into("tau", tau_row, tau)
        if not math.isfinite(ring.inputs[i].dot(self._ones)):  # one sum for q, q̇ and τ
            refuse_non_finite(seconds, q_row, measured, tau_row)
        if self._filter is not None:
            self._filter.update(seconds, q_row, measured, dq_row)
        if ring.count == 0:
            self._observer.reset(q_row, dq_row)
            f_hat = self._observer.estimate
        else:
            held = ring.tau[(i - 1) % ring.capacity]
            f_hat = self._update(q_row, dq_row, held, seconds - self._last)
        out = self._out
        np.copyto(out, f_hat)
        ring.f_hat[i] = out
        ring.t[i] = seconds
        ring.count += 1
        self._last = seconds
        if self._detector is not None:
            code = self._detector.update(seconds, self._view)
            if code and self._on_contact is not None:
                self._on_contact(code, seconds)
        if self._timed:
            ring.cost_ns[i] = time.perf_counter_ns() - start
        return self._view

    def latest(self) -> tuple[float, np.ndarray, np.ndarray] | None:
        """(t [s], q (nq,), f̂ (nv,)) of the last sample, copies; ``None`` before the first.

        For a viewer in another thread: it allocates; a step meanwhile may mix two samples.
        """
        ring = self.ring
        if ring.count == 0:
            return None
        i = (ring.count - 1) % ring.capacity
        return float(ring.t[i]), ring.q[i].copy(), ring.f_hat[i].copy()

    def finish(self) -> LiveResult:
        """End the run: the log, the estimate, the contacts (an open event ends at the last
        sample) and the timing. Later ``step`` calls are refused; a second ``finish`` returns
        the same rows. Call it once the loop has stopped (it reads its rows without a lock).

        Raises:
            InvalidInputError: no sample was taken.
        """
        ring = self.ring
        if ring.count == 0:
            raise InvalidInputError("expected at least one sample before finish(), got none")
        if ring.dropped:
            warnings.warn(
                f"the live run outgrew its capacity of {ring.capacity} rows: the first"
                f" {ring.dropped} were dropped and the log holds the last {ring.capacity}",
                NdoWarning,
                stacklevel=2,
            )
        contacts: tuple[Contact, ...] = ()
        if self._detector is not None:
            if not self._finished:
                code = self._detector.finish(self._last)
                if code and self._on_contact is not None:
                    self._on_contact(code, self._last)
            contacts = tuple(self._detector.events)
        self._finished, self._last = True, math.inf
        log = JointLog(
            t=ring.ordered("t"),
            q=ring.ordered("q"),
            dq=ring.ordered("dq"),
            tau=ring.ordered("tau"),
            joint_names=self._names,
            start_ns=self._t0_ns,
            source="live",
        )
        observer = self._observer
        estimate = Estimate(
            log.t.copy(),
            ring.ordered("f_hat"),
            self._names,
            type(observer).__name__,
            observer_settings(observer),
        )
        cost = ring.ordered("cost_ns")
        timing = None if cost is None else StepTiming(cost * 1e-9)
        return LiveResult(
            log, estimate, contacts, timing, ring.dropped, ring.ordered("dq_measured")
        )
