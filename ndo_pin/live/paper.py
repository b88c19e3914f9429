"""The paper's experiment on a Franka: computed torque with and without the NDO's compensation.

The arm tracks one slow sinusoid per joint about a working pose, with computed torque on
the NOMINAL model (``ndo_pin.live.torque.TorqueLaw``: the robot adds gravity itself), once
without and once with f̂ subtracted, while the true arm carries a payload the model does not
know and has the drives' friction (franky-sim: MuJoCo's ``frictionloss`` and damping). The
tracking error with the NDO is the paper's claim (cf. Figs. 3 and 6, ``ndo_pin.sim``).

The nominal model (:func:`franka_nominal`) is the robot's URDF (``model_urdf``) plus what a
Franka's own controller assumes too: the hand it reports in its state (``m_ee``, ``F_x_Cee``,
``I_ee``), which its gravity compensation includes, and the drives' rotor inertia. Without the
hand, the law subtracts gravity the robot never added (an offset of 2–3 N·m on joints 2 and 4
that no observer sees, as f̂ is measured from the torque the robot applied); without the rotor
inertia the wrist's nominal inertia is 4× (joints 5, 6) to 700× (joint 7) too small, and the
compensated joint 7 ran into its limit (measured on franky-sim). Unknown to it: the payload,
friction, damping, and the MJCF's differences from the URDF.

Nothing here imports a robot library: :func:`run_paper` takes the arm as anything with
``track(estimator, law)`` (``ndo_pin.live.franka.Franka``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin

from ndo_pin.errors import InvalidInputError
from ndo_pin.live.estimator import LiveEstimator
from ndo_pin.live.torque import SAMPLE_PERIOD, TorqueLaw
from ndo_pin.observers.nonlinear import NonlinearDisturbanceObserver
from ndo_pin.sim.payload import Payload, with_payload
from ndo_pin.sim.reference import Reference, SinusoidalReference

__all__ = [
    "FR3_ARMATURE",
    "FR3_HAND",
    "FR3_START",
    "PaperResult",
    "PaperSetup",
    "TrackingRun",
    "franka_nominal",
    "observer_gain",
    "paper_reference",
    "run_paper",
]

# franky-sim 1.0.4, assets/fr3.xml: each joint's armature [kg·m²] (checked by a test).
FR3_ARMATURE = (0.195, 0.195, 0.195, 0.195, 0.074, 0.074, 0.074)
# The Franka Hand as franky-sim 1.0.4 reports it (base_simulator.RobotParameters: m_ee, F_x_Cee,
# I_ee) and adds to its gravity model at the flange link8 (checked by a test).
FR3_HAND = Payload(0.73, "link8", com=(-0.01, 0.0, 0.03), inertia=(0.001, 0.0025, 0.0017))
# franky-sim's start pose, the usual "ready" pose of a Franka [rad].
FR3_START = (0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785)

_AMPLITUDE = (0.4, 0.25, 0.3, 0.3, 0.4, 0.3, 0.4)  # [rad]
_FREQUENCY = (0.2, 0.3, 0.25, 0.35, 0.3, 0.4, 0.35)  # [Hz]: no two joints in lock step
_LIMIT_MARGIN = 0.2  # [rad] kept from every position limit by the reference
_SPEED_SHARE = 0.5  # the reference's peak speed stays below this share of the limits [–]


def franka_nominal(
    model: pin.Model,
    hand: Payload | None = FR3_HAND,
    armature: tuple[float, ...] | None = FR3_ARMATURE,
) -> pin.Model:
    """The controller's model: a copy of ``model`` with the hand and the rotor inertias.

    Args:
        model: the robot's URDF model (``load_model`` of ``Franka.urdf``), not modified.
        hand: the end effector the robot reports and compensates; None for none.
        armature: rotor inertia per joint [kg·m²] (nv,); None keeps the model's.
    """
    nominal = with_payload(model, hand) if hand is not None else pin.Model(model)
    if armature is not None:
        rotor = np.asarray(armature, dtype=float)
        if rotor.shape != (model.nv,) or not np.all(np.isfinite(rotor)) or np.any(rotor < 0):
            raise InvalidInputError(
                f"expected armature as {model.nv} finite values >= 0 [kg·m²], got {armature!r}"
            )
        nominal.armature = rotor
    return nominal


def paper_reference(
    model: pin.Model,
    start: tuple[float, ...] = FR3_START,
    amplitude: tuple[float, ...] = _AMPLITUDE,
    frequency: tuple[float, ...] = _FREQUENCY,
) -> SinusoidalReference:
    """q_d,i(t) = start_i + a_i sin(2π f_i t), checked to be safe on ``model``.

    It starts at ``start`` with a velocity (the law's first row), stays 0.2 rad inside every
    position limit and below half of every velocity limit.

    Raises:
        InvalidInputError: a reference that would leave those bounds (names the joint).
    """
    reference = SinusoidalReference(tuple(start), tuple(amplitude), tuple(frequency),
                                    (0.0,) * len(start))  # fmt: skip
    if reference.nv != model.nv:
        raise InvalidInputError(f"expected a reference for {model.nv} joints, got {reference.nv}")
    o, a, f = (np.asarray(x, dtype=float) for x in (start, amplitude, frequency))
    low, high = model.lowerPositionLimit + _LIMIT_MARGIN, model.upperPositionLimit - _LIMIT_MARGIN
    speed = np.abs(a) * 2.0 * np.pi * f
    for j in range(model.nv):
        name = model.names[j + 1]
        if not (low[j] <= o[j] - abs(a[j]) and o[j] + abs(a[j]) <= high[j]):
            raise InvalidInputError(
                f"expected joint {name}'s reference {o[j]:.3f} ± {abs(a[j]):.3f} rad within its"
                f" limits less {_LIMIT_MARGIN} rad, [{low[j]:.3f}, {high[j]:.3f}]"
            )
        if speed[j] > _SPEED_SHARE * model.velocityLimit[j]:
            raise InvalidInputError(
                f"expected joint {name}'s peak reference speed {speed[j]:.2f} rad/s below half"
                f" its limit {model.velocityLimit[j]:.2f} rad/s"
            )
    return reference


def observer_gain(model: pin.Model, q: np.ndarray, bandwidth: float) -> np.ndarray:
    """Y = ω·M(q) [N·m·s/rad] (nv, nv): the NDO's L = Y M⁻¹ is ω·I at q, every joint alike.

    The paper's Y = c·X would give the light wrist joints (M ≈ 0.1 kg·m² with their rotors) a
    bandwidth ~15× that of the shoulder's (0.8–1.8 kg·m²); one ω for all keeps the loop's
    margin for the robot's delay on every joint.
    """
    M = pin.crba(model, model.createData(), np.asarray(q, dtype=float))
    M = np.triu(M) + np.triu(M, 1).T
    return float(bandwidth) * M


@dataclass(frozen=True)
class PaperSetup:
    """The experiment's numbers.

    Attributes:
        kp: computed-torque K_p [1/s²].
        kd: computed-torque K_d [1/s].
        bandwidth: the NDO's ω of Y = ω·M(q_start) [rad/s].
        duration: how long each run tracks [s] (real time on a robot or franky-sim).
        transient: start of the evaluation window [s] (the observer's start-up).
        payload: the mass the simulator adds at the hand [kg] (``SimSpec.payload``); the
            model does not know it.
    """

    kp: float = 100.0
    kd: float = 20.0
    bandwidth: float = 30.0
    duration: float = 3.0
    transient: float = 1.0
    payload: float = 1.5


@dataclass(frozen=True, eq=False)
class TrackingRun:
    """One run, sampled at every cycle of the robot (N samples, up to ``duration``: the
    cycles until the stop lands are left out).

    Attributes:
        compensated: whether f̂ was subtracted.
        t: time since the run's first cycle [s] (N,).
        q_d: the reference [rad] (N, nv).
        q: measured positions [rad] (N, nv).
        tau: measured total joint torque (``tau_J``) [N·m] (N, nv).
        f_hat: the NDO's estimate [N·m] (N, nv) (computed in both runs, applied in one).
        rmse: RMS of q_d − q per joint over transient < t ≤ duration [rad] (nv,).
    """

    compensated: bool
    t: np.ndarray
    q_d: np.ndarray
    q: np.ndarray
    tau: np.ndarray
    f_hat: np.ndarray
    rmse: np.ndarray

    @property
    def rmse_norm(self) -> float:
        """Euclidean norm over joints of ``rmse`` [rad]."""
        return float(np.linalg.norm(self.rmse))

    @property
    def tau_peak(self) -> np.ndarray:
        """max |τ| per joint [N·m] (nv,)."""
        return np.abs(self.tau).max(axis=0)


@dataclass(frozen=True, eq=False)
class PaperResult:
    """Both runs of :func:`run_paper`.

    Attributes:
        without: computed torque alone.
        with_ndo: computed torque minus f̂.
        setup: the numbers used.
    """

    without: TrackingRun
    with_ndo: TrackingRun
    setup: PaperSetup

    @property
    def ratio(self) -> float:
        """Tracking RMSE norm without / with the NDO [–] (the paper's gain)."""
        return self.without.rmse_norm / self.with_ndo.rmse_norm


def _tracking_run(law: TorqueLaw, result: Any, setup: PaperSetup) -> TrackingRun:
    if result.dropped:
        raise InvalidInputError(
            f"expected the whole run in the log, but its first {result.dropped} rows were dropped"
        )
    log = result.log
    t = np.asarray(log.t) - log.t[0]
    rows = np.minimum(np.rint(t / SAMPLE_PERIOD).astype(int), len(law.q_d) - 1)
    q_d = law.q_d[rows]
    window = (t > setup.transient) & (t <= setup.duration + 1e-9)
    if not window.any():
        raise InvalidInputError(
            f"expected a run longer than the transient {setup.transient} s, got {t[-1]:.3f} s"
        )
    rmse = np.sqrt(np.mean((q_d - log.q)[window] ** 2, axis=0))
    kept = t <= setup.duration + 1e-9  # what follows is the stop, not the experiment
    return TrackingRun(law.compensate, t[kept], q_d[kept], np.asarray(log.q)[kept],
                       np.asarray(log.tau)[kept], np.asarray(result.estimate.f_hat)[kept],
                       rmse)  # fmt: skip


def run_paper(
    arm: Any,
    model: pin.Model,
    setup: PaperSetup = PaperSetup(),
    reference: Reference | None = None,
) -> PaperResult:
    """Track the reference twice on ``arm``: without, then with the NDO's compensation.

    Args:
        arm: the robot adapter (``ndo_pin.live.franka.Franka``): ``track(estimator, law)``
            moves to the law's start, then runs it in torque control.
        model: the controller's and observer's model (:func:`franka_nominal`).
        setup: gains, bandwidth, duration.
        reference: q_d(t); default :func:`paper_reference` on ``model``.

    Returns:
        Both runs; ``ratio`` is the paper's gain.
    """
    reference = paper_reference(model) if reference is None else reference
    start = reference.sample(0.0)[0]
    gain = observer_gain(model, start, setup.bandwidth)
    # Room for the cycles until the stop lands (seconds on a busy machine): a dropped first
    # row would shift the reference against the log.
    capacity = round((setup.duration + 30.0) / SAMPLE_PERIOD)
    runs = []
    for compensate in (False, True):
        estimator = LiveEstimator(NonlinearDisturbanceObserver(model, gain), capacity=capacity)
        law = TorqueLaw(model, reference, setup.duration, kp=setup.kp, kd=setup.kd,
                        compensate=compensate)  # fmt: skip
        arm.track(estimator, law)
        runs.append(_tracking_run(law, estimator.finish(), setup))
    return PaperResult(runs[0], runs[1], setup)
