"""How ``LiveEstimator.step`` takes a sample's arrays into the recorder's rows, and refuses
a bad one: the checks off its steady path (a float64 array of the right shape is copied as
it is; anything else is read as ``real_array`` reads it, its message naming the argument)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ndo_pin.checks import real_array
from ndo_pin.errors import InvalidInputError

__all__ = ["copy_into", "refuse_non_finite"]

_FLOAT64 = np.dtype(np.float64)


def copy_into(name: str, row: np.ndarray, value: ArrayLike) -> None:
    """Copy ``value`` into ``row`` (one of q (nq,), dq or tau (nv,)), checked."""
    if type(value) is np.ndarray and value.dtype is _FLOAT64 and value.shape == row.shape:
        row[:] = value
        return
    array = real_array(name, value, copy=False, size=len(row))
    if array.shape != row.shape:
        raise InvalidInputError(f"expected {name} of shape {row.shape}, got shape {array.shape}")
    row[:] = array


def refuse_non_finite(seconds: float, *rows: np.ndarray) -> None:
    """Raise for the sample at ``seconds`` [s] whose rows (q, dq, tau) did not sum finite:
    the first non-finite entry, or entries whose sum overflows."""
    for name, row in zip(("q", "dq", "tau"), rows, strict=True):
        bad = np.flatnonzero(~np.isfinite(row))
        if bad.size:
            raise InvalidInputError(
                f"expected finite {name}, got {row[bad[0]]} at index {bad[0]}"
                f" (t = {seconds!r} s); the sample was refused"
            )
    raise InvalidInputError(  # finite entries whose sum overflows: absurd, refused too
        f"expected q, dq and tau of a robot, got entries summing beyond 1.8e308 (t ="
        f" {seconds!r} s); the sample was refused"
    )
