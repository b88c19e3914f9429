"""What ``estimate_payload`` returns and warns: a rigid load's estimate and its two warnings.

Units: mass [kg], lengths [m], inertia [kg·m²], torques [N·m], times [s].
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ndo_pin.errors import NdoWarning

__all__ = ["PayloadEstimate", "PayloadWarning", "PoorExcitationWarning"]


class PoorExcitationWarning(NdoWarning):
    """The poses of a log do not excite some parameter; its estimate is not from the data."""


class PayloadWarning(NdoWarning):
    """A payload estimate that is not a load: a mass not above its noise, a COM out of reach."""


@dataclass(frozen=True, eq=False)
class PayloadEstimate:
    """A rigid load's inertial parameters estimated from the residual.

    Attributes:
        mass: m [kg].
        com: centre of mass in the frame's axes, from its origin [m], (3,).
        inertia: rotational inertia about the centre of mass, frame axes [kg·m²], (3, 3);
            None unless estimated (``inertia=True``).
        parameters: π in ``Inertia.toDynamicParameters()`` order, (4,) or (10,).
        standard_errors: of ``parameters`` (Newey–West, ``hac``), same shape (inf where
            unexcited).
        mass_std: standard error of m [kg]; inf when the log cannot separate m from the
            COM (one joint, or poses that do not excite it: a ``PayloadWarning`` says so).
        com_std: standard errors of c [m], (3,) (first order: δc ≈ (δh − c δm)/m).
        samples: samples used.
        residual_rms: RMS of f̂ + Y π per joint after the fit [N·m], (nv,).
        unexcited: names of the parameters the poses did not excite.
        frame: the frame's name.
        significant: the mass is distinguishable from zero (m > 3·mass_std, excited).
        effective_samples: independent samples the correlated residual is worth [1].
        lag: the baseline's time lag behind the log [s] (0 without a baseline).
    """

    mass: float
    com: np.ndarray
    inertia: np.ndarray | None
    parameters: np.ndarray
    standard_errors: np.ndarray
    mass_std: float
    com_std: np.ndarray
    samples: int
    residual_rms: np.ndarray
    unexcited: tuple[str, ...]
    frame: str
    significant: bool
    effective_samples: float
    lag: float = 0.0

    def __post_init__(self) -> None:
        for array in (
            self.com,
            self.inertia,
            self.parameters,
            self.standard_errors,
            self.com_std,
            self.residual_rms,
        ):
            if array is not None:
                array.flags.writeable = False
