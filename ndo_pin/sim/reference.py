"""Desired joint trajectories with analytic q̇_d and q̈_d, for any number of joints.

``SinusoidalReference``  q_d,i(t) = o_i + a_i sin(2π f_i t + φ_i): with different
                         frequencies per joint the tip of the 3R arm draws a closed 3D
                         Lissajous-like curve (cf. the paper's Figs. 5 and 8).
``MultiSineReference``   q_d,i(t) = o_i + Σ_j a_ij sin(2π f_ij t + φ_ij): rich excitation
                         (identification), several sinusoids per joint.
``TrajectoryReference``  any user function t (N,) -> (q_d, q̇_d, q̈_d), each (N, nv).

All three have ``nv`` and ``sample(t)``, which is what a ``Scenario`` needs (``Reference``).
Builders from a model's joint limits are in ``ndo_pin.sim.excitation``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike

from ndo_pin.errors import InvalidInputError

__all__ = ["MultiSineReference", "Reference", "SinusoidalReference", "TrajectoryReference"]

Samples = tuple[np.ndarray, np.ndarray, np.ndarray]


@runtime_checkable
class Reference(Protocol):
    """A desired joint trajectory: its joint count and its samples."""

    @property
    def nv(self) -> int:
        """Number of joints."""
        ...

    def sample(self, t: ArrayLike) -> Samples:
        """(q_d [rad], q̇_d [rad/s], q̈_d [rad/s²]) at times t [s], (N,) -> each (N, nv)."""
        ...


class _Sines:
    """What both sums of sines share: ``nv`` and their terms as arrays (ω = 2π f [rad/s])."""

    offset: tuple[float, ...]
    amplitude: tuple
    frequency: tuple
    phase: tuple

    @property
    def nv(self) -> int:
        """Number of joints."""
        return len(self.offset)

    @cached_property
    def _arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        o, a, f, p = (
            np.array(x, float) for x in (self.offset, self.amplitude, self.frequency, self.phase)
        )
        return o, a, 2.0 * np.pi * f, p


@dataclass(frozen=True)
class SinusoidalReference(_Sines):
    """q_d(t) = offset + amplitude ∘ sin(2π frequency t + phase), per joint.

    Attributes:
        offset: o [rad], (nv,).
        amplitude: a [rad], (nv,).
        frequency: f [Hz], (nv,).
        phase: φ [rad], (nv,).
    """

    offset: tuple[float, ...]
    amplitude: tuple[float, ...]
    frequency: tuple[float, ...]
    phase: tuple[float, ...]

    def __post_init__(self) -> None:
        lengths = {len(self.offset), len(self.amplitude), len(self.frequency), len(self.phase)}
        if len(lengths) != 1:
            raise InvalidInputError(
                "expected offset, amplitude, frequency and phase of one length, got"
                f" {self.offset}, {self.amplitude}, {self.frequency}, {self.phase}"
            )

    def sample(self, t: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Desired position [rad], velocity [rad/s] and acceleration [rad/s²].

        Args:
            t: a time [s], or times of shape (N,).

        Returns:
            (q_d, q̇_d, q̈_d), each (nv,) for a scalar t, else (N, nv).
        """
        offset, amplitude, omega, phase = self._arrays
        t = np.asarray(t, dtype=float)
        angle = np.multiply.outer(t, omega) + phase
        sin, cos = np.sin(angle), np.cos(angle)
        return (
            offset + amplitude * sin,
            amplitude * omega * cos,
            -amplitude * omega**2 * sin,
        )


@dataclass(frozen=True)
class MultiSineReference(_Sines):
    """q_d,i(t) = o_i + Σ_j a_ij sin(2π f_ij t + φ_ij), per joint i.

    Attributes:
        offset: o [rad], (nv,).
        amplitude: a [rad], (nv, m): m sinusoids per joint.
        frequency: f [Hz], (nv, m).
        phase: φ [rad], (nv, m).
    """

    offset: tuple[float, ...]
    amplitude: tuple[tuple[float, ...], ...]
    frequency: tuple[tuple[float, ...], ...]
    phase: tuple[tuple[float, ...], ...]

    def __post_init__(self) -> None:
        shapes = {np.shape(x) for x in (self.amplitude, self.frequency, self.phase)}
        shape = next(iter(shapes))
        if len(shapes) != 1 or len(shape) != 2 or shape[0] != len(self.offset):
            raise InvalidInputError(
                "expected amplitude, frequency and phase of one shape (nv, m) with nv ="
                f" len(offset) = {len(self.offset)}, got shapes"
                f" {[np.shape(x) for x in (self.amplitude, self.frequency, self.phase)]}"
            )

    def sample(self, t: ArrayLike) -> Samples:
        """Desired position [rad], velocity [rad/s] and acceleration [rad/s²].

        Args:
            t: a time [s], or times of shape (N,).

        Returns:
            (q_d, q̇_d, q̈_d), each (nv,) for a scalar t, else (N, nv).
        """
        offset, amplitude, omega, phase = self._arrays
        angle = np.multiply.outer(np.asarray(t, dtype=float), omega) + phase  # (..., nv, m)
        sin, cos = np.sin(angle), np.cos(angle)
        return (
            offset + (amplitude * sin).sum(axis=-1),
            (amplitude * omega * cos).sum(axis=-1),
            -(amplitude * omega**2 * sin).sum(axis=-1),
        )


@dataclass(frozen=True)
class TrajectoryReference:
    """A user trajectory: ``function(t) -> (q_d, q̇_d, q̈_d)`` for times t (N,) [s].

    Attributes:
        function: returns three arrays of shape (N, nv) [rad, rad/s, rad/s²]; must be
            picklable (module level) to run in process pools or on a cluster.
        nv: number of joints it describes.
    """

    function: Callable[[np.ndarray], Samples]
    nv: int

    def sample(self, t: ArrayLike) -> Samples:
        """The function's samples, checked: each (N, nv) for times (N,) [s].

        Raises:
            InvalidInputError: the function returned other shapes or non-finite values.
        """
        t = np.asarray(t, dtype=float)
        arrays = tuple(np.asarray(x, dtype=float) for x in self.function(t))
        expected = (*t.shape, self.nv)
        if len(arrays) != 3 or any(x.shape != expected for x in arrays):
            raise InvalidInputError(
                f"expected the trajectory function to return (q, dq, ddq) of shape {expected},"
                f" got shapes {[x.shape for x in arrays]}"
            )
        if not all(np.all(np.isfinite(x)) for x in arrays):
            raise InvalidInputError("expected finite values from the trajectory function")
        return arrays
