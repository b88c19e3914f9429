"""The paper's two simulation cases as readable, frozen scenario definitions.

Section 4 of the paper fixes the arm (Table 1), computed-torque control, the observer gain
c = 50, and the two cases: (1) torque ripple only; (2) friction in all joints plus an
unknown load. Everything else is left open; the values chosen here, in ONE place, are:

==================  ===========================================================  ==========
quantity            value                                                        source
==================  ===========================================================  ==========
arm                 "arm3r": Table 1 (1 m, 2 kg, 0.166 kg·m² links)              paper
observer gain       c = 50, Y = c·X (eqs. 12–13)                                 paper
controller          computed torque, K_p = 25 s⁻², K_d = 10 s⁻¹ (ω_n = 5 rad/s,   chosen
                    critically damped): modest gains so the uncompensated error
                    is visible, as in the paper's Figs. 3 and 6
sampling            dt = 1 ms control period, zero-order hold, RK4 sub-steps     chosen
                    ≤ 1 ms
horizon             10 s; metrics after a 1 s transient (observer start-up:      chosen
                    f̂ starts at 0 while f_dis does not)
reference           q1 = 0.8 sin(2π·0.1 t), q2 = 0.6 + 0.3 sin(2π·0.2 t),        chosen
                    q3 = −1.4 + 0.4 sin(2π·0.2 t + π/2) [rad]: a closed 3D
                    curve of the tip (cf. Figs. 5 and 8)
ripple (case 1)     time ripple A = (3, 5, 2) N·m at 0.25 Hz plus cogging        chosen
                    A = (2, 3, 1) N·m, 3 periods/rad; amplitudes ~10 % of the
                    joint-2 gravity torque (≈ 30 N·m)
friction (case 2)   Coulomb + viscous, the form of Chen et al. (2000), the       form:
                    paper's ref. [11]; F_c = (5, 5, 3) N·m, F_v = (3, 3, 2)      ref. [11];
                    N·m·s/rad, tanh-regularised with v_s = 0.01 rad/s             values chosen
payload (case 2)    2 kg point-like mass at the tip (solid sphere, r = 5 cm),    chosen
                    one link's mass; the sweep runs 0–5 kg
==================  ===========================================================  ==========

Ref. [11]: W.-H. Chen, D. J. Ballance, P. J. Gawthrop, J. O'Reilly, "A nonlinear disturbance
observer for robotic manipulators", IEEE Trans. Ind. Electron. 47(4):932–938, 2000.

Why the ripple is slow: at c = 50 the slow eigenvalues of L = c·X·M⁻¹ on this arm are
≈ 9–25 s⁻¹, so the observer rejects disturbances well only below a few rad/s. A time
ripple at 0.5 Hz is still rejected ≈ 5×, at 1 Hz only ≈ 2.5–5× (notebook
``01_paper_reproduction``); faster ripple needs a larger c.

Change any of these with ``dataclasses.replace`` (or ``Scenario.with_payload_mass``). A
``Scenario`` works for any robot: ``Scenario(robot="panda")`` tracks one sinusoid per joint
inside the joint limits (``sim.excitation``), and every field sized per joint is checked
against the model when the run is built.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import pinocchio as pin

from ndo_pin.errors import InvalidInputError
from ndo_pin.friction import JointFriction
from ndo_pin.sim.contacts import ContactForce
from ndo_pin.sim.excitation import sinusoids_within_limits
from ndo_pin.sim.payload import Payload
from ndo_pin.sim.plant import Plant
from ndo_pin.sim.reference import Reference, SinusoidalReference
from ndo_pin.sim.ripple import CoggingRipple, SinusoidalRipple

__all__ = [
    "FRICTION_PAYLOAD",
    "PLANTS",
    "REFERENCE",
    "RIPPLE",
    "SCENARIOS",
    "Scenario",
    "build_plant",
]

PLANTS = ("pinocchio", "mujoco")

REFERENCE = SinusoidalReference(
    offset=(0.0, 0.6, -1.4),
    amplitude=(0.8, 0.3, 0.4),
    frequency=(0.1, 0.2, 0.2),
    phase=(0.0, 0.0, 1.5707963267948966),
)
"""The paper cases' reference on the 3R arm (see the table above)."""


@dataclass(frozen=True)
class Scenario:
    """One simulation case: the true plant's differences, the controller, the timing.

    Attributes:
        name: short key (``"ripple"``, ``"friction_payload"``).
        title: one-line description for tables and figures.
        robot: the NOMINAL model: a name or path for ``load_model``, or a ``pin.Model``.
        reference: the desired joint trajectory (a ``sim.reference.Reference``); ``None``
            for one sinusoid per joint inside the joint limits (``sinusoids_within_limits``).
        plant_model: the TRUE robot when it differs from the nominal one (perturbed
            inertias, ``armature`` set; same joints); ``None`` for the nominal model.
        payload: unknown payload (from its ``attach_time`` on), or ``None``.
        friction: joint friction, or ``None``.
        ripples: torque ripples (may be empty).
        contacts: external wrenches on the plant, J_fᵀ w each (may be empty).
        gain: observer gain c of Y = c·X [N·m·s/rad] (for observers given as a class).
        kp: computed-torque K_p [1/s²], a scalar or one per joint (``simulate`` without
            ``controller=``; another law has its own gains).
        kd: computed-torque K_d [1/s], a scalar or one per joint.
        dt: control (and observer sampling) period [s].
        duration: simulated time [s].
        transient: initial time left out of the metrics [s].
        substeps: RK4 sub-steps of the plant per control period, ≥ 1.
        velocity_noise: σ of white noise on the measured q̇ [rad/s], ≥ 0 (0: none).
        seed: seed of the noise.
        tip_frame: frame whose path is recorded; ``None`` for the model's tip
            (``ndo_pin.models.frames.tip_frame``).
        plant: the integrator of the true robot, one of ``PLANTS``: ``"pinocchio"`` (RK4
            on ABA) or ``"mujoco"`` (the bundled arm in MuJoCo, ``sim.mujoco_plant``: a
            different integrator, for exploratory runs).
    """

    name: str = "custom"
    title: str = ""
    robot: str | pin.Model = "arm3r"
    reference: Reference | None = None
    plant_model: pin.Model | None = None
    payload: Payload | None = None
    friction: JointFriction | None = None
    ripples: tuple[CoggingRipple | SinusoidalRipple, ...] = ()
    contacts: tuple[ContactForce, ...] = ()
    gain: float = 50.0
    kp: float | tuple[float, ...] = 25.0
    kd: float | tuple[float, ...] = 10.0
    dt: float = 1e-3
    duration: float = 10.0
    transient: float = 1.0
    substeps: int = 1
    velocity_noise: float = 0.0
    seed: int = 0
    tip_frame: str | None = None
    plant: str = "pinocchio"

    def __post_init__(self) -> None:
        object.__setattr__(self, "ripples", tuple(self.ripples))
        object.__setattr__(self, "contacts", tuple(self.contacts))
        if not all(isinstance(c, ContactForce) for c in self.contacts):
            raise InvalidInputError(
                f"expected contacts as ContactForce objects, got {self.contacts!r}"
            )
        if not (math.isfinite(self.dt) and self.dt > 0.0 and self.duration >= self.dt):
            raise InvalidInputError(
                f"expected dt > 0 and duration >= dt [s], got {self.dt!r}, {self.duration!r}"
            )
        if not (isinstance(self.substeps, int) and self.substeps >= 1):
            raise InvalidInputError(f"expected substeps as an integer >= 1, got {self.substeps!r}")
        if not (math.isfinite(self.velocity_noise) and self.velocity_noise >= 0.0):
            raise InvalidInputError(
                f"expected velocity_noise >= 0 [rad/s], got {self.velocity_noise!r}"
            )
        if self.plant not in PLANTS:
            raise InvalidInputError(f"expected plant in {PLANTS}, got {self.plant!r}")

    def reference_for(self, model: pin.Model) -> Reference:
        """The reference on ``model``, checked for its joint count.

        Raises:
            InvalidInputError: a reference for another number of joints.
        """
        reference = self.reference if self.reference is not None else sinusoids_within_limits(model)
        if reference.nv != model.nv:
            raise InvalidInputError(
                f"expected a reference for {model.nv} joints, got one for {reference.nv}"
                " (reference=None gives sinusoids inside the joint limits of any robot)"
            )
        return reference

    def with_payload_mass(self, mass: float) -> Scenario:
        """This scenario with the payload's mass replaced [kg].

        Frame, mass centre, attach time and shape are kept: the principal moments scale with
        the mass (same body, different density).
        """
        payload = self.payload or Payload(mass=0.0)
        scale = float(mass) / payload.mass if payload.mass > 0.0 else 0.0
        inertia = tuple(scale * moment for moment in payload.inertia)
        return dataclasses.replace(
            self, payload=dataclasses.replace(payload, mass=float(mass), inertia=inertia)
        )


def build_plant(scenario: Scenario, nominal: pin.Model) -> Plant:
    """The scenario's true robot around the nominal model (which is not modified)."""
    if scenario.plant == "mujoco":
        from ndo_pin.sim.mujoco_plant import MujocoPlant

        return MujocoPlant(scenario, nominal)
    return Plant(
        nominal,
        actual=scenario.plant_model,
        payload=scenario.payload,
        friction=scenario.friction,
        ripples=scenario.ripples,
        contacts=scenario.contacts,
        substeps=scenario.substeps,
    )


RIPPLE = Scenario(
    name="ripple",
    title="Case 1: torque ripple only",
    reference=REFERENCE,
    ripples=(
        SinusoidalRipple(
            amplitude=(3.0, 5.0, 2.0), frequency=(0.25, 0.25, 0.25), phase=(0.0, 1.0, 2.0)
        ),
        CoggingRipple(amplitude=(2.0, 3.0, 1.0), harmonic=(3.0, 3.0, 3.0), phase=(0.0, 0.0, 0.0)),
    ),
)
"""The paper's case 1: torque ripple on the bundled 3R arm."""

FRICTION_PAYLOAD = Scenario(
    name="friction_payload",
    title="Case 2: friction in all joints + unknown 2 kg payload",
    reference=REFERENCE,
    # A solid sphere of radius 5 cm: I = 2/5 m r² about its centre.
    payload=Payload(mass=2.0, frame="tip", inertia=(0.002, 0.002, 0.002)),
    friction=JointFriction(coulomb=(5.0, 5.0, 3.0), viscous=(3.0, 3.0, 2.0), form="tanh"),
)
"""The paper's case 2: friction in every joint and an unknown 2 kg payload at the tip."""

SCENARIOS = {scenario.name: scenario for scenario in (RIPPLE, FRICTION_PAYLOAD)}
"""The paper's two cases by name: ``"ripple"`` (case 1) and ``"friction_payload"`` (case 2)."""
