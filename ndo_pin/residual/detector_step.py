"""``ContactDetector``'s work per sample while nothing happens, compiled (numba): one call.

Most samples of a run are quiet: smooth f̂, compare |x − μ| with the thresholds, let the tare
follow slow drifts. In NumPy that is about a dozen small array operations a sample, each a
few microseconds in a 1 kHz callback that runs cold; here they are one call
(docs/live.md, "What a cycle costs"). The arithmetic is the detector's, in the same order,
so the events are the same to the bit (tests/test_contact_detector.py). What happens at the
start of an event and during it stays in Python (``ContactDetector``): it is rare.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from ndo_pin.errors import InvalidInputError

__all__ = [
    "ABOVE",
    "CALM",
    "NON_FINITE",
    "QUIET",
    "ROWS",
    "as_sample",
    "check_finite",
    "compiled_quiet_step",
    "quiet_step",
]

ROWS = ("x", "tare", "limit", "low", "d", "a")
"""The rows of the work array (nv columns each): smoothed f̂, tare μ, thresholds T, h·T,
d = x − μ and |d| [N·m]."""
NON_FINITE, ABOVE, QUIET, CALM = -1, 0, 1, 2
"""``quiet_step``'s codes: f̂ not finite (nothing changed); some joint above its threshold,
or not tested; every joint within its threshold; and also within h·T (calm)."""
KEEP, FILTER, START = 0, 1, 2
"""Smoothing modes: x is f̂'s copy already (or no smoothing); filter; first sample, x = f̂."""


def as_sample(f_hat, shape: tuple[int]) -> np.ndarray:
    """f̂ as the compiled step takes it: a C-contiguous float64 array of ``shape``.

    Raises:
        InvalidInputError: not an ndarray of that shape, or not of a real dtype.
    """
    if f_hat.__class__ is not np.ndarray or f_hat.shape != shape:
        raise InvalidInputError(
            f"expected f_hat as a float array of shape ({shape[0]},), got"
            f" {type(f_hat).__name__} of shape {np.shape(f_hat)}"
        )
    if f_hat.dtype.kind not in "fiu":
        raise InvalidInputError(f"expected f_hat as a real array, got dtype {f_hat.dtype}")
    return np.ascontiguousarray(f_hat, dtype=np.float64)


def check_finite(t: float, f_hat: np.ndarray, finite: np.ndarray) -> None:
    """Raise ``InvalidInputError`` naming t [s] and f̂ unless f̂ is finite (``finite``: a
    preallocated bool (nv,) array, written)."""
    np.isfinite(f_hat, out=finite)
    if not finite.all():
        raise InvalidInputError(f"expected finite f_hat at t = {t!r} s, got {f_hat.tolist()}")


@lru_cache(maxsize=1)
def compiled_quiet_step():
    """:func:`quiet_step` compiled, loaded for read-only and writable f̂ (numba imported
    here, not with the package: it costs a noticeable fraction of a second; the machine code
    is cached on disk after the first compilation). Once per process."""
    from numba import njit

    compiled = njit(cache=True)(quiet_step)
    for writeable in (True, False):  # both kinds of f̂ now (compiling takes seconds the first
        sample = np.zeros(1)  # time on a machine), not at a live loop's first sample
        sample.flags.writeable = writeable
        compiled(sample, np.zeros((len(ROWS), 1)), KEEP, 0.5, True, 0.5)
    return compiled


def quiet_step(f_hat, work, mode, alpha, idle, gain):
    """Smooth, form d and |d|, and (``idle``) test and track the tare.

    Args:
        f_hat: the estimate [N·m], (nv,).
        work: the detector's state, rows ``ROWS``, (6, nv) float64, updated in place.
        mode: ``KEEP``, ``FILTER`` (x += (f̂ − x)·alpha) or ``START`` (x = f̂); with ``KEEP``
            d is formed from f̂ itself when there is no smoothing (the caller passes x as f̂
            once x holds the sample).
        alpha: the smoothing filter's weight; idle: test the thresholds;
        gain: the tare's step toward x on a quiet sample, min(1, dt/track) (0: none).

    Returns:
        ``NON_FINITE`` (only checked when smoothing), ``ABOVE``, ``QUIET`` or ``CALM``.
    """
    n = f_hat.shape[0]
    if mode != KEEP:
        for i in range(n):
            if not np.isfinite(f_hat[i]):
                return NON_FINITE
        for i in range(n):
            if mode == FILTER:
                work[0, i] += (f_hat[i] - work[0, i]) * alpha
            else:
                work[0, i] = f_hat[i]
        source = work[0]
    else:
        source = f_hat
    quiet, calm = True, True
    for i in range(n):
        d = source[i] - work[1, i]
        a = abs(d)
        work[4, i] = d
        work[5, i] = a
        if not a <= work[2, i]:  # NaN fails it too
            quiet = False
        elif not a <= work[3, i]:
            calm = False
    if not (idle and quiet):
        return ABOVE
    if gain > 0.0:
        for i in range(n):
            work[4, i] *= gain
            work[1, i] += work[4, i]
    return CALM if calm else QUIET
