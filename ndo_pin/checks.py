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
    "int64_array",
    "int64_number",
    "integer",
    "model_data",
    "positive_vector",
    "real_array",
]

_REAL_KINDS = frozenset("iuf")
_INT64 = (-(2**63), 2**63 - 1)


def _has_bool(value: object) -> bool:
    """A bool anywhere in nested lists/tuples (NumPy would make it 1.0 without a word)."""
    if isinstance(value, bool | np.bool_):
        return True
    return isinstance(value, list | tuple) and any(_has_bool(v) for v in value)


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
        if isinstance(value, list | tuple) and _has_bool(value):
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


def int64_number(name: str, value: object, unit: str = "[ns]") -> int:
    """``value`` as an int within int64 (a time stamp in ns, a seed of NumPy's size).

    Raises:
        InvalidInputError: not an integer (a float, a string, a bool, None), or beyond int64.
    """
    if isinstance(value, np.ndarray) and value.ndim == 0:
        value = value[()]
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Integral):
        raise InvalidInputError(f"expected {name} {unit} as an integer, got {_short(value)}")
    if not _INT64[0] <= int(value) <= _INT64[1]:
        raise InvalidInputError(
            f"expected {name} {unit} within int64 (|x| < 2**63 ≈ 9.2e18), got {_short(value)}"
        )
    return int(value)


def int64_array(name: str, value: ArrayLike) -> np.ndarray:
    """``value`` as an int64 array (integer time stamps [ns]), exactly or not at all.

    Floats are accepted only where they hold integers (a float array of stamps would
    otherwise be truncated toward zero); unsigned values ≥ 2**63 would wrap to negative.

    Raises:
        InvalidInputError: strings, booleans, complex, fractional or non-finite floats, or
            values beyond int64.
    """
    try:
        if isinstance(value, list | tuple) and _has_bool(value):
            raise TypeError
        raw = np.asarray(value)
        if raw.dtype.kind == "O":  # Python ints beyond int64, or mixed types
            items = raw.ravel().tolist()
            if not all(isinstance(v, numbers.Integral) and not isinstance(v, bool) for v in items):
                raise TypeError
            if items and not (_INT64[0] <= min(items) and max(items) <= _INT64[1]):
                raise OverflowError
            return raw.astype(np.int64)
    except OverflowError:
        raise InvalidInputError(
            f"expected {name} within int64 (|x| < 2**63 ≈ 9.2e18), got {_short(value)}"
        ) from None
    except (TypeError, ValueError):
        raise InvalidInputError(
            f"expected {name} as integers (not strings, booleans or complex), got {_short(value)}"
        ) from None
    if raw.dtype.kind == "i":
        return raw.astype(np.int64)
    if raw.dtype.kind == "u":
        if raw.size and int(raw.max()) > _INT64[1]:
            raise InvalidInputError(
                f"expected {name} within int64 (< 2**63), got the unsigned {int(raw.max())}"
            )
        return raw.astype(np.int64)
    if raw.dtype.kind == "f":
        with np.errstate(invalid="ignore"):
            whole = np.isfinite(raw) & (raw == np.round(raw))
            inside = (raw >= -(2.0**63)) & (raw < 2.0**63)
        bad = np.flatnonzero(~(whole & inside))
        if bad.size:
            raise InvalidInputError(
                f"expected {name} as integers within int64, got {float(raw.ravel()[bad[0]])!r} at"
                f" index {int(bad[0])} (a float: would be truncated)"
            )
        return raw.astype(np.int64)
    raise InvalidInputError(
        f"expected {name} as integers (not strings, booleans or complex), got {_short(value)}"
    )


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
