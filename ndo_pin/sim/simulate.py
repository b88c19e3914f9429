"""Run one ``Scenario`` in closed loop on the engine: computed torque, any observers.

Observers are given as an instance (reset first), a class (built as ``cls(model,
gain=scenario.gain)``), or an ``ObserverFactory`` ``factory(model) -> observer``, always on
the NOMINAL model; ``observer=`` takes one, ``observers=`` a sequence or a label -> spec
mapping, all fed the same samples (``sim.engine``). The default is the paper's NDO with the
scenario's gain c. ``compensate`` picks the one whose estimate the controller subtracts.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from functools import lru_cache
from typing import Union

import numpy as np
import pinocchio as pin

from ndo_pin.errors import InvalidInputError
from ndo_pin.models.frames import tip_frame
from ndo_pin.models.loading import load_model
from ndo_pin.observers.base import DisturbanceObserver, ObserverFactory
from ndo_pin.observers.nonlinear import NonlinearDisturbanceObserver
from ndo_pin.sim.controller import ComputedTorqueController, TrackingController
from ndo_pin.sim.engine import run_loop, sample_count
from ndo_pin.sim.results import SimulationResult
from ndo_pin.sim.scenarios import Scenario, build_plant

__all__ = ["ObserverSpec", "build_observers", "nominal_model", "scenario_model", "simulate"]

ObserverSpec = Union[DisturbanceObserver, type, ObserverFactory]  # noqa: UP007
"""An observer instance, an observer class ``cls(model, gain=...)``, or an ObserverFactory."""


@lru_cache(maxsize=8)
def nominal_model(robot: str) -> pin.Model:
    """The nominal model of ``robot``, loaded once per process (shared: do not modify it)."""
    return load_model(robot)


def scenario_model(scenario: Scenario) -> pin.Model:
    """The scenario's nominal model (loaded once per process for a name)."""
    return (
        scenario.robot if isinstance(scenario.robot, pin.Model) else nominal_model(scenario.robot)
    )


def _build(spec: ObserverSpec, model: pin.Model, gain: float) -> DisturbanceObserver:
    if isinstance(spec, type):  # a class passes the protocol check on its attributes
        observer = spec(model, gain=gain)
    elif isinstance(spec, DisturbanceObserver):
        observer = spec
    elif callable(spec):
        observer = spec(model)
    else:
        observer = spec
    if not isinstance(observer, DisturbanceObserver) or isinstance(observer, type):
        raise InvalidInputError(
            f"expected an observer with model, estimate, update and reset, got {observer!r}"
        )
    if observer.model.nv != model.nv:
        raise InvalidInputError(
            f"expected an observer for nv = {model.nv}, got nv = {observer.model.nv}"
        )
    return observer


def build_observers(
    specs: Sequence[ObserverSpec] | Mapping[str, ObserverSpec], model: pin.Model, gain: float
) -> dict[str, DisturbanceObserver]:
    """Label -> observer on ``model``; labels are the mapping's keys, else class names
    (numbered from the second of a kind: ``"MomentumObserver 2"``)."""
    if isinstance(specs, Mapping):
        return {str(label): _build(spec, model, gain) for label, spec in specs.items()}
    built: dict[str, DisturbanceObserver] = {}
    for spec in specs:
        observer = _build(spec, model, gain)
        label, n = type(observer).__name__, 1
        while label in built:
            n += 1
            label = f"{type(observer).__name__} {n}"
        built[label] = observer
    return built


def _tip_frame(model: pin.Model, frame: str | None) -> str:
    if frame is None:
        return tip_frame(model)
    if not model.existFrame(frame):
        raise InvalidInputError(f"expected a frame named {frame!r} for the tip, not in the model")
    return frame


def _tip_positions(model: pin.Model, q: np.ndarray, frame: str) -> np.ndarray:
    data, frame_id = model.createData(), model.getFrameId(frame)
    tips = np.empty((len(q), 3))
    for k, qk in enumerate(q):
        pin.forwardKinematics(model, data, qk)
        tips[k] = pin.updateFramePlacement(model, data, frame_id).translation
    return tips


def simulate(
    scenario: Scenario,
    compensate: bool | str = True,
    observer: ObserverSpec | None = None,
    duration: float | None = None,
    model: pin.Model | None = None,
    observers: Sequence[ObserverSpec] | Mapping[str, ObserverSpec] | None = None,
    controller: TrackingController | None = None,
) -> SimulationResult:
    """Simulate ``scenario`` in closed loop.

    Args:
        scenario: what to simulate.
        compensate: ``True`` subtracts the first observer's estimate from the torque ("with
            NDO"), a label subtracts that observer's, ``False`` none (the observers still
            run and are recorded).
        observer: one observer spec (``ObserverSpec``); ``None`` for the paper's NDO.
        duration: simulated time [s]; ``None`` for ``scenario.duration``.
        model: the nominal model; ``None`` for ``scenario.robot``.
        observers: several specs (a sequence, or a label -> spec mapping) instead of
            ``observer``; an empty sequence runs none.
        controller: the control law on the nominal model, anything with
            ``tracking(q_des, dq_des, ddq_des)`` (``ndo_pin.sim.controller``: e.g. a
            ``JointImpedanceController`` to hold a pose as a Franka does); ``None`` for the
            paper's computed torque with ``scenario.kp`` and ``scenario.kd``.

    Returns:
        The run's samples (see ``SimulationResult``).

    Raises:
        InvalidInputError: an observer that does not follow the protocol or fits another
            model, an unknown ``compensate`` label, a reference for other joints, a
            controller without ``tracking`` or for another model.
    """
    model = scenario_model(scenario) if model is None else model
    if observers is not None and observer is not None:
        raise InvalidInputError("expected observer= or observers=, got both")
    if observers is None:
        observers = [NonlinearDisturbanceObserver if observer is None else observer]
    running = build_observers(observers, model, scenario.gain)
    labels = list(running)
    if compensate is True:
        if not labels:
            raise InvalidInputError("expected an observer to compensate with, got none")
        chosen = 0
    elif compensate is False:
        chosen = None
    elif compensate in running:
        chosen = labels.index(compensate)
    else:
        raise InvalidInputError(
            f"expected compensate as True, False or one of {labels}, got {compensate!r}"
        )
    duration = scenario.duration if duration is None else float(duration)
    dt = scenario.dt
    count = sample_count(duration, dt)
    time = np.arange(count) * dt
    q_des, dq_des, ddq_des = scenario.reference_for(model).sample(time)
    plant = build_plant(scenario, model)
    plant.reset(q_des[0], dq_des[0])
    if controller is None:
        controller = ComputedTorqueController(model, scenario.kp, scenario.kd)
    elif not callable(getattr(controller, "tracking", None)):
        raise InvalidInputError(
            f"expected a controller with tracking(q_des, dq_des, ddq_des), got"
            f" {type(controller).__name__}"
        )
    elif getattr(controller, "model", model).nv != model.nv:
        raise InvalidInputError(
            f"expected a controller for {model.nv} joints, got one for {controller.model.nv}"
        )
    control = controller.tracking(q_des, dq_des, ddq_des)
    record = run_loop(
        plant,
        control,
        list(running.values()),
        count,
        dt,
        chosen,
        scenario.velocity_noise,
        scenario.seed,
    )
    estimates = dict(zip(labels, record.estimates, strict=True))
    shown = labels[chosen or 0] if labels else ""
    tip = _tip_frame(model, scenario.tip_frame)
    return SimulationResult(
        scenario=scenario.name,
        compensated=chosen is not None,
        observer=shown,
        dt=dt,
        time=record.time,
        q=record.q,
        dq=record.dq,
        q_desired=q_des,
        dq_desired=dq_des,
        tau=record.tau,
        f_dis=record.f_dis,
        f_hat=estimates[shown] if labels else np.full_like(record.f_dis, np.nan),
        tip=_tip_positions(model, record.q, tip),
        tip_desired=_tip_positions(model, q_des, tip),
        f_ext=record.f_ext,
        dq_measured=record.dq_measured,
        estimates=estimates,
    )
