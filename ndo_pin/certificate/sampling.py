"""Where the certificate and the gain design look: a scrambled Sobol sample in the joint limits."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

__all__ = ["joint_bounds", "sobol_configurations"]


def joint_bounds(model: pin.Model) -> tuple[np.ndarray, np.ndarray]:
    """(lower, upper) joint limits clipped to [−π, π] [rad or m], each (nq,).

    Unbounded coordinates (continuous joints, missing limits) get ±π: one turn covers a
    revolute joint, and M(q) of a continuous joint's cos/sin pair is periodic.
    """
    lower = np.where(np.isfinite(model.lowerPositionLimit), model.lowerPositionLimit, -np.pi)
    upper = np.where(np.isfinite(model.upperPositionLimit), model.upperPositionLimit, np.pi)
    return np.maximum(lower, -np.pi), np.maximum(np.minimum(upper, np.pi), lower)


def sobol_configurations(model: pin.Model, n_samples: int, seed: int = 0) -> list[np.ndarray]:
    """n_samples (rounded up to a power of two) normalized configurations, each (nq,)."""
    from scipy.stats import qmc  # here: scipy.stats's import takes about a second

    lower, upper = joint_bounds(model)
    sampler = qmc.Sobol(d=model.nq, scramble=True, seed=seed)
    points = lower + sampler.random_base2(int(np.ceil(np.log2(max(n_samples, 2))))) * (
        upper - lower
    )
    return [pin.normalize(model, p) for p in points]
