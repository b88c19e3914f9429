"""Integer time stamps [ns] (ROS, bags) to a ``JointLog``'s fields, without float rounding.

The stamps stay int64 until the first kept one is subtracted: t = (t_ns − t0_ns)/1e9 [s] and
``start_ns`` = t0_ns [ns]; a stamp near 1.7e9 s held as float64 seconds would resolve only
0.24 µs. ``JointLog.from_stamps`` documents the arguments.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ndo_pin.checks import int64_array
from ndo_pin.errors import InvalidInputError, LogError
from ndo_pin.logs.fields import cleaned_fields

__all__ = ["fields_from_stamps", "offsets"]


def fields_from_stamps(
    stamps_ns: ArrayLike, q: ArrayLike, tau: ArrayLike | None, **kwargs
) -> dict[str, Any]:
    """The fields of ``JointLog.from_stamps``' log: t [s] (N,) from ``stamps_ns`` [ns] (N,),
    ``start_ns`` the first kept stamp, the rest as ``cleaned_fields`` makes them."""
    source = str(kwargs.get("source", "arrays"))
    if "t" in kwargs or "start_ns" in kwargs:
        raise LogError(f"{source}: from_stamps takes the stamps, not t or start_ns")
    try:
        ns = int64_array("stamps_ns", stamps_ns)
    except InvalidInputError as exc:
        raise LogError(f"{source}: {exc}") from None
    if ns.ndim != 1 or not len(ns):
        raise LogError(f"{source}: expected stamps_ns of shape (N,), N >= 1, got {ns.shape}")
    middle = np.int64(np.sort(ns)[len(ns) // 2])
    t = offsets(ns, middle) / 1e9
    defaults = dict(dq=None, joint_names=None, f_ext=None, f_dis=None, labels=None, current=None)
    options = {"clean": True, "source": source, "malformed": 0, **defaults, **kwargs}
    fields, keep = cleaned_fields(t, q, tau, start_ns=0, **options)
    kept = ns[keep]
    kept_offsets = offsets(kept, kept[0])
    if kept_offsets.dtype.kind == "f":  # a difference beyond int64
        raise LogError(
            f"{source}: the kept stamps span more than int64 ns (292 years): from"
            f" {int(kept[0])} to {int(kept.max())} ns"
        )
    return {**fields, "t": kept_offsets / 1e9, "start_ns": int(kept[0])}


def offsets(ns: np.ndarray, origin: np.int64) -> np.ndarray:
    """ns − origin, exact where it fits int64; where it wraps (a stamp 292 years off, which
    int64 subtraction would turn into a few ns), the float difference instead, negative
    only where the stamp is before the origin."""
    difference = ns - origin  # wraps silently on overflow
    wrapped = (ns > origin) != (difference > 0)
    wrapped &= ns != origin
    if not wrapped.any():
        return difference
    exact = difference.astype(float)
    exact[wrapped] = ns[wrapped].astype(float) - float(origin)
    return exact
