"""One body's mass and rotational inertia: what is impossible, what is suspicious, a repair.

Two levels, because real published and identified models sit on the boundary of physics:

* impossible (an error): a negative, NaN or infinite mass, non-finite or asymmetric inertia,
  or an inertia that is not positive semidefinite (a negative principal moment beyond
  rounding);
* suspicious (an :class:`~ndo_pin.errors.NdoWarning`): a massless body with a rotational
  inertia, a zero principal moment (a rod or a point mass: the mass matrix may still be
  positive definite) or principal moments that
  violate the triangle inequality a + b ≥ c, by any amount (an identified UR10e has
  a + b = c exactly; published Kinova Gen3 links miss it by up to 87 %).

The repair (``balance_inertia``) follows MuJoCo's compiler option ``balanceinertia``
(MuJoCo XML reference, ``compiler/@balanceinertia``): it replaces the principal moments by
their mean, keeping the mass, the centre of mass and the trace. ndo_pin applies it to both
defects, the zero moment included.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

__all__ = ["InertiaVerdict", "balanced_inertia", "judge_inertia"]

# Relative rounding allowed on positivity and on the triangle inequality: URDFs print 4–9
# digits and eigvalsh is accurate to ~1e-15 of the largest moment.
ROUNDING = 1e-9
ABSOLUTE = 1e-18  # [kg·m²] a billionth of a gram times a micrometre squared


class InertiaVerdict(NamedTuple):
    """What :func:`judge_inertia` found.

    Attributes:
        error: why the body is impossible, or None.
        warning: why it is suspicious (with the amount), or None.
        moments: principal moments about the centre of mass, ascending [kg·m²], (3,); NaN
            when the inertia could not be analysed.
    """

    error: str | None
    warning: str | None
    moments: np.ndarray


def _fmt(moments: np.ndarray) -> str:
    return "[" + ", ".join(f"{m:.6g}" for m in moments) + "]"


def judge_inertia(mass: float, inertia: np.ndarray) -> InertiaVerdict:
    """Classify a body's (mass [kg], inertia about its centre of mass [kg·m²], (3, 3)).

    The eigenvalues are computed on the inertia divided by its largest entry, so values near
    the float limit (1e308) give a verdict, never an overflow or a ``LinAlgError``.
    """
    nan = np.full(3, np.nan)
    if not np.isfinite(mass) or mass < 0.0:
        return InertiaVerdict(f"mass must be a finite number >= 0, got {mass!r}", None, nan)
    inertia = np.asarray(inertia, dtype=float)
    if not np.all(np.isfinite(inertia)):
        return InertiaVerdict("inertia has non-finite entries", None, nan)
    scale = float(np.abs(inertia).max())
    if scale == 0.0:
        return InertiaVerdict(None, None, np.zeros(3))
    unit = inertia / scale
    if not np.allclose(unit, unit.T, rtol=0.0, atol=1e-6):
        return InertiaVerdict("inertia tensor is not symmetric", None, nan)
    moments = np.linalg.eigvalsh(0.5 * (unit + unit.T))
    shown = moments * scale
    a, b, c = moments
    # Below ABSOLUTE kg·m², a moment is zero whatever its sign (files print noise like 1e-35).
    slack = ROUNDING * c + ABSOLUTE / scale
    if a < -slack:
        return InertiaVerdict(
            f"inertia must be positive semidefinite, principal moments are {_fmt(shown)} kg·m²",
            None,
            shown,
        )
    if mass == 0.0:
        return InertiaVerdict(
            None, f"a massless body with principal moments {_fmt(shown)} kg·m² (kept)", shown
        )
    if a <= slack:
        return InertiaVerdict(
            None,
            f"a zero principal moment: principal moments {_fmt(shown)} kg·m² (a rod or point"
            " mass; most engines need it > 0)",
            shown,
        )
    if a + b < c * (1.0 - ROUNDING):
        shortfall = (c - a - b) / c
        return InertiaVerdict(
            None,
            f"principal moments {_fmt(shown)} kg·m² violate the triangle inequality a + b >= c"
            f" by {100 * shortfall:.3g} % of c",
            shown,
        )
    return InertiaVerdict(None, None, shown)


def balanced_inertia(inertia: np.ndarray) -> np.ndarray:
    """The inertia with all principal moments replaced by their mean (MuJoCo's rule).

    Args:
        inertia: a symmetric inertia about the centre of mass [kg·m²], (3, 3).

    Returns:
        (trace/3)·I, (3, 3): the same mean moment, and the triangle inequality holds.
    """
    return np.eye(3) * (np.trace(np.asarray(inertia, dtype=float)) / 3.0)
