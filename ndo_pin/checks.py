"""Input checks shared by the algorithms and the plant: one message format everywhere.

Numbers are real: complex values (NumPy would drop the imaginary part with only a warning),
strings ("1.5" would otherwise be parsed), booleans and Python integers beyond the float
range are refused with an :class:`InvalidInputError` instead of leaking NumPy's exceptions.
"""

from __future__ import annotations

import math
import numbers

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from ndo_pin.errors import InvalidInputError

__all__ = [
    "finite_number",
    "finite_vector",
    "integer",
    "model_data",
    "positive_vector",
    "real_array",
]

_REAL_KINDS = frozenset("iuf")


def _short(value: object) -> str:
    text = repr(value)
    return text if len(text) <= 120 else text[:117] + "..."


def real_array(
    name: str, value: ArrayLike, copy: bool = True, size: int | None = None
) -> np.ndarray:
    """``value`` as a float array, refusing what is not real numbers.

    Args:
        name: the argument's name, for the message.
        value: an array or (nested) sequence of real numbers.
        copy: return a new array even when ``value`` already is a float array.
        size: the expected length, only for the message.

    Returns:
        A float64 array of ``value``'s shape.

    Raises:
        InvalidInputError: complex, string, boolean or object entries, ragged nesting, or
            integers beyond the float range.
    """
    if isinstance(value, np.ndarray) and value.dtype.kind == "f":
        return np.array(value, dtype=float) if copy else np.asarray(value, dtype=float)
    try:
        # NumPy turns a bool inside a list of floats into 1.0 without a word.
        if isinstance(value, list | tuple) and any(isinstance(v, bool | np.bool_) for v in value):
            raise TypeError
        raw = np.asarray(value)
        if raw.dtype.kind == "O":  # huge Python ints, or mixed types: each element decides
            items = raw.ravel().tolist()
            if not all(isinstance(v, numbers.Real) and not isinstance(v, bool) for v in items):
                raise TypeError
        elif raw.dtype.kind not in _REAL_KINDS:
            raise TypeError
        return raw.astype(float)
    except OverflowError:
        raise InvalidInputError(
            f"expected {name} within the float range (|x| < 1.8e308), got {_short(value)}"
        ) from None
    except (TypeError, ValueError):
        count = "" if size is None else f"{size} "
        raise InvalidInputError(
            f"expected {name} as {count}numbers (real: not complex, strings or booleans), got"
            f" {_short(value)}"
        ) from None


def finite_vector(name: str, value: ArrayLike, size: int) -> np.ndarray:
    """``value`` as a new float array of shape (size,) with finite entries.

    Args:
        name: the argument's name, for the message.
        value: a sequence or array of real numbers.
        size: the expected length.

    Returns:
        A new array (safe to keep when the caller later mutates its own), (size,).

    Raises:
        InvalidInputError: not real numbers, the wrong shape, or NaN/inf entries.
    """
    array = real_array(name, value, size=size)
    if array.shape != (size,):
        raise InvalidInputError(f"expected {name} of shape ({size},), got shape {array.shape}")
    if not np.all(np.isfinite(array)):
        raise InvalidInputError(f"expected finite values in {name}, got {array.tolist()}")
    return array


def positive_vector(name: str, value: ArrayLike, size: int) -> np.ndarray:
    """A positive finite scalar (repeated) or (size,) array of real numbers as a new (size,) array.

    Raises:
        InvalidInputError: not real numbers, the wrong shape, or entries not finite or <= 0.
    """
    array = real_array(name, value)
    if array.ndim == 0:
        array = np.full(size, float(array))
    if array.shape != (size,) or not np.all(np.isfinite(array)) or np.any(array <= 0):
        raise InvalidInputError(
            f"expected {name} as a positive finite scalar or shape ({size},), got {_short(value)}"
        )
    return array


def finite_number(name: str, value: object, unit: str = "") -> float:
    """``value`` as a finite float: a real number that is not a bool, a string or complex.

    Args:
        name: the argument's name, for the message.
        value: an int, a float or a NumPy real scalar (or 0-d array).
        unit: appended to the message, e.g. ``"[s]"``.

    Raises:
        InvalidInputError: anything else, NaN/inf, or an int beyond the float range.
    """
    if type(value) is float and math.isfinite(value):  # the per-sample case: no ABC checks
        return value
    what = f"{name} {unit}".rstrip()
    if isinstance(value, np.ndarray) and value.ndim == 0:
        value = value[()]
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Real):
        raise InvalidInputError(f"expected {what} as a real number, got {_short(value)}")
    try:
        number = float(value)
    except OverflowError:
        raise InvalidInputError(
            f"expected {what} within the float range, got an integer of"
            f" {len(str(abs(int(value))))} digits"
        ) from None
    if not math.isfinite(number):
        raise InvalidInputError(f"expected a finite {what}, got {number!r}")
    return number


def integer(name: str, value: object, low: int = 0, high: int | None = None) -> int:
    """``value`` as an int >= ``low`` (and <= ``high`` if given): an integer (NumPy's too), not
    a bool or a float.

    Raises:
        InvalidInputError: anything else, or an integer outside [low, high].
    """
    if (
        isinstance(value, bool | np.bool_)
        or not isinstance(value, numbers.Integral)
        or value < low
        or (high is not None and value > high)
    ):
        bound = f">= {low}" if high is None else f"from {low} to {high}"
        raise InvalidInputError(f"expected {name} as an integer {bound}, got {value!r:.80}")
    return int(value)


def model_data(model: pin.Model, data: pin.Data | None) -> pin.Data:
    """``data`` if it was made by a model of the same structure, else a clear error.

    Pinocchio cannot tell whose Data it is given and fails deep inside (``boost::bad_get``)
    or computes garbage; this compares the joint count, the sizes and each joint's type.

    Args:
        model: the model the caller computes with.
        data: a Data to reuse, or None for a fresh ``model.createData()``.

    Raises:
        InvalidInputError: ``data`` is not a ``pinocchio.Data`` or belongs to another model.
    """
    if data is None:
        return model.createData()
    if not isinstance(data, pin.Data):
        raise InvalidInputError(f"expected data as a pinocchio.Data, got {type(data).__name__}")
    joints = data.joints
    if (
        len(joints) != model.njoints
        or data.M.shape != (model.nv, model.nv)
        or len(data.oMf) != model.nframes
        or any(
            a.shortname().replace("JointData", "") != b.shortname().replace("JointModel", "")
            for a, b in zip(joints, model.joints, strict=True)
        )
    ):
        raise InvalidInputError(
            f"expected data created by this model ({model.njoints} joints, nv={model.nv},"
            f" {model.nframes} frames), got a Data of {len(joints)} joints, nv={data.M.shape[0]},"
            f" {len(data.oMf)} frames: pass data=model.createData() or omit it"
        )
    return data
