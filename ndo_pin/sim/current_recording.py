"""A simulated run of a current-driven arm, recorded as a UR controller's RTDE stream.

A UR (or an xArm) measures motor currents, not joint torques. The joint torque a drive
makes is τ = k_true ∘ (i − i₀) with a torque constant through the gear k_true [N·m/A] that
differs from the maker's nominal k per joint (5–20 % is what real arms show, see
docs/current.md). This module records what such an arm's driver logs of a run of
``ndo_pin.sim.simulate``: the measured current i = τ/k_true + i₀ + noise, quantised, with
the positions and velocities as ``ndo_pin.logs.record`` makes them (jitter, repeated
messages, encoder quantum, velocity noise), and writes it as ur_rtde's
``startFileRecording`` CSV (``ndo_pin.logs.rtde``). The friction, the load and the true
dynamics are the scenario's; ``target_moment`` is written as the controller would state
it, the nominal gains times the measured current: a command in nominal units, not a
measurement.
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from ndo_pin.checks import finite_vector, positive_vector
from ndo_pin.logs import JointLog
from ndo_pin.logs import record as record_log
from ndo_pin.logs.rtde import write_rtde_csv
from ndo_pin.models.source import as_model

__all__ = ["record_currents"]


def record_currents(
    result: Any,
    model: pin.Model | str,
    path: str | os.PathLike | None = None,
    *,
    torque_constant: ArrayLike,
    nominal_constant: ArrayLike | None = None,
    current_offset: float | ArrayLike = 0.0,
    current_noise: float = 0.0,
    current_resolution: float = 0.0,
    rate: float | None = None,
    jitter: float = 0.0,
    repeat_probability: float = 0.0,
    encoder_resolution: float = 0.0,
    velocity_noise: float = 0.0,
    start: float = 0.0,
    seed: int = 0,
) -> JointLog:
    """A current-driven arm's log of a simulated run, written as an RTDE CSV if ``path``.

    Args:
        result: a run of ``ndo_pin.sim.simulate`` (its ``tau`` is the true joint torque).
        model: the nominal model (names and order of the joints).
        path: the CSV to write (ur_rtde's layout), or None.
        torque_constant: k_true [N·m/A], (nv,) or a float: the drives' actual gains.
        nominal_constant: the maker's k [N·m/A] for ``target_moment`` (k_true if omitted).
        current_offset: i₀ [A], a float or (nv,).
        current_noise: σ of the measured current [A].
        current_resolution: quantum of the measured current [A]; 0 for none.
        rate, jitter, repeat_probability, encoder_resolution, velocity_noise, seed: as
            ``ndo_pin.logs.record``.
        start: the controller's clock at the first sample [s] (RTDE's ``timestamp``).

    Returns:
        The log as recorded (currents, no torques; repeats not yet dropped: a reader of the
        file, or ``log.cleaned()``, drops them), with the run's truth.

    Raises:
        InvalidInputError: gains that are not positive, offsets not finite, or what
            ``record`` raises.
    """
    model = as_model(model)
    k_true = positive_vector("torque_constant [N·m/A]", torque_constant, model.nv)
    nominal = k_true if nominal_constant is None else positive_vector(
        "nominal_constant [N·m/A]", nominal_constant, model.nv
    )  # fmt: skip
    offset = np.broadcast_to(np.asarray(current_offset, dtype=float), (model.nv,))
    offset = finite_vector("current_offset [A]", offset, model.nv)
    log = record_log(
        result,
        model,
        rate=rate,
        jitter=jitter,
        repeat_probability=repeat_probability,
        encoder_resolution=encoder_resolution,
        velocity_noise=velocity_noise,
        torque_offset=k_true * offset,  # i = τ/k + i₀ = (τ + k i₀)/k
        torque_constant=k_true,
        current_noise=current_noise,
        current_resolution=current_resolution,
        seed=seed,
        currents=True,
    )
    if path is not None:
        moment = nominal * (log.current - offset)
        write_rtde_csv(log, path, start=start, target_moment=moment)
    return log
