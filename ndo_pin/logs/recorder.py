"""Recording a simulated run the way a real arm's driver logs it: test logs with known truth.

A driver does not hand over the simulator's state. :func:`record` reproduces what it does
instead (all seeded):

* samples at its own ``rate`` (100 Hz – 1 kHz), each instant off by a ``jitter`` (standard
  deviation [s]): the samples are taken at the simulation step nearest to k/rate + noise,
  so every kept sample is an exact state of the run and its stamp is exact (integer ns);
* ``repeat_probability``: the driver publishes its previous message again with a new stamp
  (the true sample of that instant is lost), which the readers' cleaning drops;
* encoder quantisation of q (``encoder_resolution`` [rad]); white ``velocity_noise`` on q̇;
* torque as current × gain: i = (τ + offset)/K + noise, quantised to ``current_resolution``,
  logged as K·i, with a constant ``torque_offset`` (sensor or current bias).

Friction and a payload attached mid-log are the simulated scenario's (``Scenario``); their
effect is in the run's f_dis, which the log keeps as ground truth with f_ext and labels.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from ndo_pin.checks import (
    finite_number,
    finite_vector,
    int64_number,
    integer,
    positive_vector,
)
from ndo_pin.errors import InvalidInputError
from ndo_pin.logs.joint_log import JointLog
from ndo_pin.logs.model_order import model_joint_names, positions
from ndo_pin.models.source import as_model

__all__ = ["START_NS", "record"]

START_NS = 1_700_000_000_000_000_000
"""Default absolute time of the first sample [ns] (Nov 2023: ROS stamps are that large)."""


def _nonnegative(name: str, value: float) -> float:
    value = finite_number(name, value)
    if not value >= 0.0:
        raise InvalidInputError(f"expected {name} >= 0, got {value!r}")
    return value


def _indices(time: np.ndarray, rate: float, jitter: float, rng) -> np.ndarray:
    """Simulation steps nearest to k/rate + jitter, strictly increasing."""
    step = float(np.median(np.diff(time)))
    wanted = np.arange(time[0], time[-1] + 0.5 * step, 1.0 / rate)
    if jitter:
        wanted = wanted + rng.normal(0.0, jitter, len(wanted))
    index = np.clip(np.rint((wanted - time[0]) / step).astype(int), 0, len(time) - 1)
    keep = np.ones(len(index), bool)
    keep[1:] = index[1:] > np.maximum.accumulate(index)[:-1]  # jitter may reorder: drop
    return index[keep]


def record(
    result: Any,
    model: pin.Model | str,
    *,
    rate: float | None = None,
    jitter: float = 0.0,
    repeat_probability: float = 0.0,
    encoder_resolution: float = 0.0,
    velocity_noise: float = 0.0,
    torque_offset: float | ArrayLike = 0.0,
    torque_constant: float | ArrayLike = 1.0,
    current_noise: float = 0.0,
    current_resolution: float = 0.0,
    start_ns: int = START_NS,
    seed: int = 0,
    currents: bool = False,
) -> JointLog:
    """A driver's log of a simulated run (module docstring), with the run's truth attached.

    Args:
        result: a run of ``ndo_pin.sim.simulate`` (``time``, ``q``, ``dq``, ``tau``,
            ``f_dis`` and, if present, ``f_ext``).
        model: the robot's model (a name, a URDF path or a ``pinocchio.Model``) for the
            joint names; the run's nominal model.
        rate: samples per second [Hz]; the simulation's own rate if omitted.
        jitter: standard deviation of the sampling instants [s].
        repeat_probability: chance that a message repeats the previous one, in [0, 1).
        encoder_resolution: quantum of the logged positions [rad]; 0 for none.
        velocity_noise: standard deviation of white noise on the logged q̇ [rad/s].
        torque_offset: constant bias of the logged torque [N·m], a float or (nv,).
        torque_constant: K, torque per ampere (motor constant × gear ratio) [N·m/A], a float
            or (nv,); the logged torque is K times the measured current.
        current_noise: standard deviation of the measured current [A].
        current_resolution: quantum of the measured current [A]; 0 for none.
        start_ns: the absolute stamp of the first sample [ns].
        seed: seed of every random choice.
        currents: log the measured currents [A] (``current``) instead of K times them: a
            current-driven arm's log (UR, xArm), with no torques (``tau`` None).

    Returns:
        The log: t from integer ns stamps, (t_ns − t0_ns)/1e9; f_dis and f_ext the run's
        truth at the logged samples; labels ``"repeat"`` on the repeated messages, else
        ``"sample"``. Repeats stay in the log (drop them with ``log.cleaned()``).

    Raises:
        InvalidInputError: negative noise levels, a rate above the simulation's, a
            probability outside [0, 1).
    """
    model = as_model(model)
    rng = np.random.default_rng(integer("seed", seed))
    start_ns = int64_number("start_ns", start_ns)
    time = np.asarray(result.time, dtype=float)
    sim_rate = 1.0 / float(np.median(np.diff(time)))
    rate = sim_rate if rate is None else float(rate)
    if not (np.isfinite(rate) and 0.0 < rate <= sim_rate * (1.0 + 1e-9)):
        raise InvalidInputError(f"expected 0 < rate <= {sim_rate:.6g} Hz, got {rate!r}")
    jitter, velocity_noise = _nonnegative("jitter", jitter), _nonnegative("noise", velocity_noise)
    current_noise = _nonnegative("current_noise", current_noise)
    if not 0.0 <= finite_number("repeat_probability", repeat_probability) < 1.0:
        raise InvalidInputError(f"expected repeat_probability in [0, 1), got {repeat_probability}")
    nv = model.nv
    gains = positive_vector("torque_constant [N·m/A]", torque_constant, nv)
    offset = np.asarray(torque_offset) if np.ndim(torque_offset) else np.full(nv, torque_offset)
    offset = finite_vector("torque_offset [N·m]", offset, nv)

    index = _indices(time, rate, jitter, rng)
    ns = np.rint((time[index] - time[index[0]]) * 1e9).astype(np.int64)
    q = positions(model, np.asarray(result.q)[index])
    if encoder_resolution:
        resolution = _nonnegative("encoder_resolution", encoder_resolution)
        q = np.rint(q / resolution) * resolution
    dq = np.asarray(result.dq)[index] + rng.normal(0.0, 1.0, (len(index), nv)) * velocity_noise
    current = (np.asarray(result.tau)[index] + offset) / gains
    current = current + rng.normal(0.0, 1.0, current.shape) * current_noise
    if current_resolution:
        step = _nonnegative("current_resolution", current_resolution)
        current = np.rint(current / step) * step
    tau = gains * current

    repeat = rng.random(len(index)) < float(repeat_probability)
    repeat[0] = False
    source = np.arange(len(index))
    for k in np.flatnonzero(repeat):  # a repeat of a repeat sends the same message again
        source[k] = source[k - 1]
    truth = {name: getattr(result, name, None) for name in ("f_dis", "f_ext")}
    return JointLog(
        t=ns / 1e9,
        q=q[source],
        dq=dq[source],
        tau=None if currents else tau[source],
        current=current[source] if currents else None,
        joint_names=model_joint_names(model),
        f_dis=None if truth["f_dis"] is None else np.asarray(truth["f_dis"])[index],
        f_ext=None if truth["f_ext"] is None else np.asarray(truth["f_ext"])[index],
        labels=np.where(repeat, "repeat", "sample"),
        start_ns=int(start_ns),
        source="record",
    )
