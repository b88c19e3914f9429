"""Two runs of one trajectory, unloaded and loaded, side by side: what the load changed.

``calibrate_drive_gains`` compares the motor currents of a loaded run with those of an
unloaded run of the same trajectory. The runs start at different instants and are sampled
with different jitter; they are aligned as the payload's baseline is (``alignment``: the
lag λ from the positions' cross-correlation, q_U(t + λ) ≈ q_L(t)), and refuted as one
trajectory when their aligned positions still differ by more than ``MISMATCH`` of the
motion's spread. Both runs' velocities and currents pass the same zero-phase low-pass
(``identification.filtering``), so Δi = i_L(t) − i_U(t + λ) and the load regressor built
from the loaded run's filtered motion carry the same delay (none) and bandwidth.

The loaded arm also tracks its trajectory slightly differently (a computed-torque or PD
controller yields under the load): the arm's own torque then differs between the runs by
ΔRNEA = RNEA(q_L, q̇_L, q̈_L) − RNEA(q_U, q̇_U, q̈_U)(t + λ), which the model computes; on the
tests' UR5 the loaded run tracks up to 33 mrad (RMS, elbow) off the unloaded one, and ΔRNEA
is 1–2 % of the load's torque on the loaded joints (7 % on the base joint).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from ndo_pin.errors import InvalidInputError
from ndo_pin.identification.filtering import log_rate, lowpass
from ndo_pin.logs import JointLog, configuration
from ndo_pin.residual.alignment import resample, time_lag

__all__ = ["MISMATCH", "PairedRuns", "paired_runs"]

MISMATCH = 0.1
"""Largest RMS difference of the aligned positions, as a share of the motion's RMS spread,
for two runs to count as one trajectory (tracking differences under the tests' 2.8 kg load:
4.4 %)."""


class PairedRuns(NamedTuple):
    """The loaded run's samples used and the unloaded run read at t + λ.

    Attributes:
        t: the loaded run's stamps [s], (n,).
        q: its positions (Pinocchio configurations), (n, nq).
        dq, ddq: its filtered velocity and acceleration [rad/s, rad/s²], (n, nv).
        current: its filtered motor currents [A], (n, nv).
        lag: λ from the positions [s].
        step: the unloaded run's median period [s].
        unloaded: λ ↦ (filtered currents [A] (n, nv), RNEA of the arm [N·m] (n, nv)) of the
            unloaded run at t + λ.
        mismatch: the aligned positions' RMS difference / the motion's RMS spread.
    """

    t: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray
    current: np.ndarray
    lag: float
    step: float
    unloaded: Callable[[float], tuple[np.ndarray, np.ndarray]]
    mismatch: float


def _rnea(model: pin.Model, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray) -> np.ndarray:
    data = model.createData()
    return np.array([pin.rnea(model, data, q[k], dq[k], ddq[k]) for k in range(len(q))])


def _uniform(log: JointLog, cutoff: float) -> tuple[np.ndarray, ...]:
    """(t, q, q̇, q̈, i) of the log on a uniform grid of its median period, low-passed alike.

    A driver's stamps jitter (the tests' RTDE stream: 1 to 4 ms steps around 2 ms); a
    low-pass designed for uniform samples and a derivative on the jittered stamps would
    disagree by a high-frequency error of the size of the signal's slope times the jitter,
    so the raw samples are interpolated onto the grid first.
    """
    rate = log_rate(log.t, cutoff)
    grid = log.t[0] + np.arange(int(np.floor((log.t[-1] - log.t[0]) * rate)) + 1) / rate
    q = resample(grid, log.t, log.q)
    velocity = lowpass(resample(grid, log.t, log.dq), cutoff, rate)
    current = lowpass(resample(grid, log.t, np.asarray(log.current, float)), cutoff, rate)
    return grid, q, velocity, np.gradient(velocity, grid, axis=0), current


def paired_runs(
    model: pin.Model, unloaded: JointLog, loaded: JointLog, *, cutoff: float, edge: float = 0.3
) -> PairedRuns:
    """Align the runs (both in the model's joint order, with velocities and currents).

    Args:
        model: the model.
        unloaded, loaded: the two runs.
        cutoff: the low-pass cut-off [Hz].
        edge: seconds left out at both ends of each run (the filter's start-up) [s].

    Raises:
        InvalidInputError: runs that overlap less than half of the loaded one once aligned,
            or whose aligned positions differ like two trajectories (``MISMATCH``).
    """
    lag = time_lag(loaded.t, loaded.q, unloaded.t, unloaded.q)
    step = float(np.median(np.diff(unloaded.t)))
    low = max(loaded.t[0], unloaded.t[0] - lag) + edge
    high = min(loaded.t[-1], unloaded.t[-1] - lag) - edge
    duration = loaded.t[-1] - loaded.t[0]
    if high - low < 0.5 * duration:
        raise InvalidInputError(
            f"expected the unloaded run to cover at least half of the loaded run's {duration:.4g}"
            f" s once aligned (lag {lag:.4g} s), it covers {max(high - low, 0.0):.4g} s: runs of"
            " the same trajectory, of similar length"
        )
    inside = (loaded.t >= low + _SLACK * step) & (loaded.t <= high - _SLACK * step)
    aligned = resample(loaded.t[inside] + lag, unloaded.t, unloaded.q)
    moving = loaded.q[inside] - loaded.q[inside].mean(axis=0)
    spread = float(np.sqrt(np.mean(moving**2)))
    difference = aligned - loaded.q[inside]
    mismatch = float(np.sqrt(np.mean(difference**2))) / max(spread, 1e-12)
    if mismatch > MISMATCH:
        worst = int(np.argmax(np.sqrt(np.mean(difference**2, axis=0))))
        raise InvalidInputError(
            "expected two runs of the same trajectory, got positions that differ by"
            f" {100 * mismatch:.0f} % of the motion's spread after the best alignment (lag"
            f" {lag:.4g} s; most on {loaded.joint_names[worst]!r}, at most"
            f" {100 * MISMATCH:.0f} % for one trajectory)"
        )
    t_l, q_l, dq_l, ddq_l, i_l = _uniform(loaded, cutoff)
    t_u, q_u, dq_u, ddq_u, i_u = _uniform(unloaded, cutoff)
    keep = (t_l >= low + _SLACK * step) & (t_l <= high - _SLACK * step)
    # every few samples suffice below the cut-off: 8 per cut-off period
    stride = max(1, int(1.0 / (8.0 * cutoff * float(np.median(np.diff(t_l))))))
    keep = np.flatnonzero(keep)[::stride]
    t_l, q_l, dq_l, ddq_l, i_l = (x[keep] for x in (t_l, q_l, dq_l, ddq_l, i_l))
    config = configuration(model, q_l)
    own = _rnea(model, config, dq_l, ddq_l)

    def unloaded_at(at_lag: float) -> tuple[np.ndarray, np.ndarray]:
        at = t_l + at_lag
        arm = _rnea(
            model,
            configuration(model, resample(at, t_u, q_u)),
            resample(at, t_u, dq_u),
            resample(at, t_u, ddq_u),
        )
        return resample(at, t_u, i_u), own - arm

    return PairedRuns(t_l, config, dq_l, ddq_l, i_l, lag, step, unloaded_at, mismatch)


_SLACK = 2.0  # unloaded periods kept clear of its ends, for the lag's refinement
