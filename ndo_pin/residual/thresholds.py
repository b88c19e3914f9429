"""Contact thresholds from a quiet window: the tare, the spread, and the floors under them.

In a window without contact the residual f̂_j is the model's static error at that pose (the
tare μ_j) plus noise. The tare is the window's mean; the threshold is

    T_j = max(k·σ_j, FLOOR, RELATIVE_FLOOR·|μ_j|, threshold_j)

with σ_j the window's standard deviation about its least-squares line in time (the static
error is taken out, not counted as noise, and so is a slow trend: an arm still settling into
its hold drifts by 0.1–0.2 N·m/s on a held Panda's shoulder and elbow in the first seconds,
which about the mean alone counts as 0.05–0.1 N·m more spread, i.e. 0.3–0.6 N·m more
threshold at k = 6), k = 6 (a Gaussian sample exceeds 6σ with probability 2e-9) and
``threshold_j`` the user's own level when one is given with the window. The floors stand for
what a short quiet window cannot show:

* ``FLOOR`` = 0.4 N·m: a torque sensor or current reading quantised to ~0.01–0.1 N·m can
  sit on one or two codes for a whole second (σ near 0), and a touch moves the arm a little,
  which changes the static model error by a few tenths of a N·m on a Panda-sized arm; a
  hand-tared far joint's threshold of 0.02–0.08 N·m raised false alarms and placed contacts
  beyond the touched link (issue 17), and 0.3 or 0.35 N·m still did on the recorded logs
  tests/test_contacts_recorded.py tunes on. 0.4 N·m keeps the smallest touches of interest
  (1 N·m) at more than two thresholds;
* ``RELATIVE_FLOOR`` = 0.1 of the tare: the static error the tare removes is itself a
  fraction of the gravity torque, and that fraction comes back, scaled, as soon as the pose
  changes by the few milliradians a touch and the joints' stiction leave it at.

The numbers are checked on recorded logs of a held Panda by tests/test_contacts_recorded.py.
"""

from __future__ import annotations

import math

import numpy as np

from ndo_pin.errors import InvalidInputError

__all__ = [
    "FLOOR",
    "MIN_QUIET_SAMPLES",
    "QUIET",
    "RELATIVE_FLOOR",
    "SMOOTH",
    "K",
    "QuietSpan",
    "QuietWindow",
]

QUIET = 1.0
"""[s]: the default quiet window, the first second of the estimate (API and CLI alike)."""
K = 6.0
"""The default multiple of the quiet window's standard deviation."""
FLOOR = 0.4
"""[N·m]: the least threshold on any joint (module docstring)."""
RELATIVE_FLOOR = 0.1
"""The least threshold as a fraction of the joint's |tare| (module docstring)."""
MIN_QUIET_SAMPLES = 10
"""Fewer samples in the quiet window give no usable spread."""
SMOOTH = 1.0
"""[samples]: the time constant of the first-order filter the detector applies to f̂ before
the window and every test (``ndo_pin.residual.detector``)."""


class QuietWindow:
    """Running mean and spread of f̂ over a quiet window, O(nv) per sample, no allocation.

    Sums are taken about the window's first sample and time (shifted sums): a tare of
    several N·m next to a spread of 0.01 N·m loses no digits in Σx² − (Σx)²/n. The sums of
    u = t − t_first and u·x give the trend's share of the variance, cov(u, x)²/var(u).

    Args:
        nv: joints.
    """

    def __init__(self, nv: int) -> None:
        self._shift = np.zeros(nv)
        self._sum = np.zeros(nv)
        self._squares = np.zeros(nv)
        self._scratch = np.zeros(nv)
        self._cross = np.zeros(nv)  # Σ u·(x − shift)
        self._product = np.zeros(nv)
        self._t0 = self._u = self._uu = 0.0  # first t [s], Σu [s], Σu² [s²]
        self.count = 0

    def reset(self) -> None:
        """Forget every sample."""
        self._sum[:] = 0.0
        self._squares[:] = 0.0
        self._cross[:] = 0.0
        self._u = self._uu = 0.0
        self.count = 0

    def add(self, t: float, f_hat: np.ndarray) -> None:
        """Take one sample at t [s]: f̂ [N·m], (nv,)."""
        if self.count == 0:
            self._shift[:] = f_hat
            self._t0 = t
        np.subtract(f_hat, self._shift, out=self._scratch)
        self._sum += self._scratch
        u = t - self._t0
        self._u += u
        self._uu += u * u
        np.multiply(self._scratch, u, out=self._product)
        self._cross += self._product
        self._scratch *= self._scratch
        self._squares += self._scratch
        self.count += 1

    def mean(self, out: np.ndarray) -> np.ndarray:
        """The mean [N·m] into ``out`` (nv,)."""
        np.divide(self._sum, self.count, out=out)
        out += self._shift
        return out

    def levels(
        self, k: float, floor: float, relative_floor: float, threshold: np.ndarray | None
    ) -> tuple[np.ndarray, np.ndarray]:
        """(tare μ, thresholds T) [N·m], each (nv,), by the module docstring's rule.

        Raises:
            InvalidInputError: fewer than ``MIN_QUIET_SAMPLES`` samples, or a non-finite
                sample among them.
        """
        n = self.count
        if n < MIN_QUIET_SAMPLES:
            raise InvalidInputError(
                f"expected at least {MIN_QUIET_SAMPLES} samples in the quiet window, got {n}"
            )
        mean = self._sum / n
        variance = self._squares / n - mean * mean
        u_mean = self._u / n
        u_variance = self._uu / n - u_mean * u_mean
        if u_variance > 0.0:  # the trend's share: cov(u, x)² / var(u)
            covariance = self._cross / n - u_mean * mean
            variance -= covariance * covariance / u_variance
        spread = np.sqrt(np.maximum(variance, 0.0))
        tare = mean + self._shift
        if not (np.all(np.isfinite(tare)) and np.all(np.isfinite(spread))):
            bad = [j for j in range(len(tare)) if not math.isfinite(tare[j] + spread[j])]
            raise InvalidInputError(
                f"expected finite f_hat in the quiet window, got NaN or inf on joint(s)"
                f" {[j + 1 for j in bad]} (numbered from 1)"
            )
        limit = np.maximum(k * spread, np.maximum(floor, relative_floor * np.abs(tare)))
        if threshold is not None:
            limit = np.maximum(limit, threshold)
        return tare, limit


class QuietSpan:
    """Which samples make the quiet window, and the window's running sums (``QuietWindow``).

    Args:
        nv: joints.
        quiet: (t0, t1, relative) [s], relative meaning from the first sample offered; or
            ``None`` with ``samples``.
        samples: the first ``samples`` samples offered, instead of a span of time.
    """

    def __init__(self, nv: int, quiet: tuple[float, float, bool] | None, samples: int | None):
        self._quiet, self._samples = quiet, samples
        self.window = QuietWindow(nv)
        self._first = math.nan

    def reset(self) -> None:
        """Forget every sample offered."""
        self.window.reset()
        self._first = math.nan

    def take(self, t: float, x: np.ndarray) -> tuple[bool, bool]:
        """Offer the sample x [N·m] (nv,) at t [s]: (over, used), whether the window ends
        with it and whether it went into the window (a sample before the span is not used,
        and the window is not over)."""
        if math.isnan(self._first):
            self._first = t
        if self._samples is not None:
            inside, after = self.window.count < self._samples, False
        else:
            t0, t1, relative = self._quiet
            if relative:
                t0, t1 = t0 + self._first, t1 + self._first
            inside, after = t0 <= t <= t1, t > t1
        if inside:
            self.window.add(t, x)
            if self._samples is None or self.window.count < self._samples:
                return False, True
            after = True
        return after, inside
