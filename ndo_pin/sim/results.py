"""The record of one closed-loop simulation run."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

__all__ = ["SimulationResult"]


@dataclass(frozen=True, eq=False)
class SimulationResult:
    """Samples of one run at the control instants t_k = k·dt, k = 0 … N−1.

    Attributes:
        scenario: the scenario's name.
        compensated: whether the controller subtracted an estimate (the "with NDO" run).
        observer: label of the observer in ``f_hat`` (the compensating one, else the first;
            "" if none ran).
        dt: control period [s].
        time: t_k [s], (N,).
        q: configuration [rad], (N, nq).
        dq: true velocity [rad/s], (N, nv).
        q_desired: desired configuration [rad], (N, nq).
        dq_desired: desired velocity [rad/s], (N, nv).
        tau: motor torque held over [t_k, t_k+1], [N·m], (N, nv).
        f_dis: true total disturbance at t_k as the nominal model sees it,
            τ + f_dis = M q̈ + C q̇ + G (nominal M, C, G; the plant's q̈ just after t_k under
            tau[k]) [N·m], (N, nv).
        f_hat: the ``observer``'s estimate at t_k, read before tau[k] was chosen [N·m],
            (N, nv); NaN where no observer ran.
        tip: actual tip position in the world [m], (N, 3).
        tip_desired: tip position at q_desired [m], (N, 3).
        f_ext: the contacts' part of f_dis, Σ J_fᵀ w_f at (q_k, t_k) [N·m], (N, nv); zeros
            without contacts.
        dq_measured: q̇ as the controller and observers read it (with the velocity noise)
            [rad/s], (N, nv).
        estimates: every observer's f̂_k by label, in the order given [N·m], each (N, nv).
    """

    scenario: str
    compensated: bool
    observer: str
    dt: float
    time: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    q_desired: np.ndarray
    dq_desired: np.ndarray
    tau: np.ndarray
    f_dis: np.ndarray
    f_hat: np.ndarray
    tip: np.ndarray
    tip_desired: np.ndarray
    f_ext: np.ndarray | None = None
    dq_measured: np.ndarray | None = None
    estimates: Mapping[str, np.ndarray] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.f_ext is None:
            object.__setattr__(self, "f_ext", np.zeros_like(self.f_dis))
        if self.dq_measured is None:
            object.__setattr__(self, "dq_measured", self.dq)
        for array in (
            self.time,
            self.q,
            self.dq,
            self.q_desired,
            self.dq_desired,
            self.tau,
            self.f_dis,
            self.f_hat,
            self.tip,
            self.tip_desired,
            self.f_ext,
            self.dq_measured,
            *self.estimates.values(),
        ):
            array.flags.writeable = False

    @property
    def tracking_error(self) -> np.ndarray:
        """q_d − q [rad], (N, nq)."""
        return self.q_desired - self.q

    @property
    def estimation_error(self) -> np.ndarray:
        """f_dis − f̂ [N·m], (N, nv)."""
        return self.f_dis - self.f_hat
