"""Observer gains: the paper's p(q̇) = c·X·q̇ (eqs. 12–13) or a general matrix Y, p = Y q̇.

Every gain is bounded by :data:`MAX_GAIN` in magnitude: beyond it dt·Y swamps any mass matrix
in double precision (and Y + Yᵀ can overflow), so such a gain is refused rather than
producing an observer whose first update overflows.
"""

from __future__ import annotations

import math
import numbers

import numpy as np
from numpy.typing import ArrayLike

from ndo_pin.checks import real_array
from ndo_pin.errors import GainError, InvalidInputError

__all__ = [
    "MAX_GAIN",
    "gain_matrix",
    "lower_triangular_ones",
    "min_symmetric_eigenvalue",
    "positive_gain",
    "real_gain_array",
]

MAX_GAIN = 1e12  # largest |entry| of any gain, in the gain's own unit


def lower_triangular_ones(nv: int) -> np.ndarray:
    """X of eq. (12): the (nv, nv) lower-triangular matrix of ones."""
    return np.tril(np.ones((nv, nv)))


def positive_gain(name: str, value: object, unit: str, expected: str | None = None) -> float:
    """A scalar gain in (0, MAX_GAIN] as a float.

    Args:
        name: the gain's name, for the message.
        value: an int, a float or a NumPy real scalar.
        unit: the gain's unit, for the message.
        expected: the message for a value that is not a real number, if not the default.

    Raises:
        GainError: not a real number (strings, complex, bools), not finite, ≤ 0, or too large.
    """
    if isinstance(value, np.ndarray) and value.ndim == 0:
        value = value[()]
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Real):
        raise GainError(
            expected or f"expected {name} as a number: a positive float {unit}, got {value!r:.80}"
        )
    try:
        number = float(value)
    except OverflowError:  # a Python int beyond the float range
        number = math.inf
    if not (math.isfinite(number) and 0.0 < number <= MAX_GAIN):
        raise GainError(
            f"expected a positive finite {name}, got {number!r} ({unit}, at most {MAX_GAIN:g})"
        )
    return number


def real_gain_array(name: str, value: ArrayLike) -> np.ndarray:
    """A new float array of a gain's entries, finite and at most MAX_GAIN in magnitude.

    Raises:
        GainError: not real numbers, non-finite or too large entries.
    """
    try:
        array = real_array(name, value)
    except InvalidInputError as exc:
        raise GainError(str(exc)) from None
    if not np.all(np.isfinite(array)):
        raise GainError(f"expected a finite {name}, got non-finite entries")
    if array.size and np.abs(array).max() > MAX_GAIN:
        raise GainError(
            f"expected {name} entries of magnitude <= {MAX_GAIN:g}, got {np.abs(array).max():.3g}"
        )
    return array


def min_symmetric_eigenvalue(matrix: np.ndarray) -> float:
    """λ_min((Y + Yᵀ)/2), computed on a scaled copy so that it cannot overflow."""
    scale = float(np.abs(matrix).max()) or 1.0
    scaled = matrix / scale
    return float(np.linalg.eigvalsh(0.5 * (scaled + scaled.T))[0]) * scale


def gain_matrix(nv: int, gain: float | ArrayLike) -> np.ndarray:
    """The gain matrix Y of p(q̇) = Y q̇ [N·m·s/rad for revolute joints], (nv, nv).

    Args:
        nv: the model's number of velocity coordinates.
        gain: a positive scalar c ≤ MAX_GAIN, meaning the paper's Y = c·X; or an (nv, nv)
            matrix Y whose symmetric part Y + Yᵀ is positive definite (the observer's error
            then decays for every dt, see ``certify``).

    Returns:
        A new read-only (nv, nv) array.

    Raises:
        GainError: gain is not real, not finite, not positive, too large, singular, or of the
            wrong shape.
    """
    if np.ndim(gain) == 0 and not isinstance(gain, list | tuple):
        expected = f"expected a positive float or an ({nv}, {nv}) matrix, got {gain!r:.80}"
        c = positive_gain("scalar gain c", gain, "[N·m·s/rad]", expected)
        matrix = c * lower_triangular_ones(nv)
    else:
        matrix = real_gain_array("gain matrix", gain)
        if matrix.shape != (nv, nv):
            raise GainError(
                f"expected a scalar gain or a gain matrix of shape ({nv}, {nv}), got shape"
                f" {matrix.shape}"
            )
        singular_values = np.linalg.svd(matrix, compute_uv=False)
        if singular_values[-1] <= 1e-12 * singular_values[0]:
            raise GainError(
                "expected an invertible gain matrix Y, got a singular one (smallest singular"
                f" value {singular_values[-1]:.3g})"
            )
        smallest = 2.0 * min_symmetric_eigenvalue(matrix)
        if smallest <= 0.0:
            raise GainError(
                "expected a gain matrix Y with Y + Yᵀ positive definite (else no multiple of it"
                f" is stable), got smallest eigenvalue of Y + Yᵀ {smallest:.3g}"
            )
    matrix.setflags(write=False)
    return matrix
