"""Exception hierarchy: every error ndo_pin raises on purpose derives from :class:`NdoError`.

Subclasses also derive from the built-in exception that describes them (``ValueError``,
``FileNotFoundError``, ``KeyError``), so callers may catch either.
"""

from __future__ import annotations

__all__ = [
    "GainError",
    "IdentificationError",
    "InvalidInputError",
    "LogError",
    "LogNotFoundError",
    "MissingDependencyError",
    "ModelError",
    "ModelNotFoundError",
    "NdoError",
    "NdoWarning",
    "UnknownRobotError",
    "UrdfError",
]


class NdoError(Exception):
    """Base class of all ndo_pin errors."""


class InvalidInputError(NdoError, ValueError):
    """A sample (q, dq, tau, dt) or another argument has the wrong shape or a non-finite value."""


class GainError(NdoError, ValueError):
    """An observer gain that is not positive, not finite, singular or of the wrong shape."""


class IdentificationError(NdoError, RuntimeError):
    """An identification's convex program could not be solved (infeasible or solver failure)."""


class ModelError(NdoError, ValueError):
    """A model that is physically invalid (mass, inertia, mass matrix not positive definite)."""


class UrdfError(ModelError):
    """A URDF file that cannot be parsed or describes an invalid robot."""


class ModelNotFoundError(NdoError, FileNotFoundError):
    """A URDF path that does not exist."""


class LogError(NdoError, ValueError):
    """A joint log (arrays, a file, its columns or rows) that cannot be used as one."""


class LogNotFoundError(NdoError, FileNotFoundError):
    """A log file that does not exist."""


class MissingDependencyError(NdoError, ImportError):
    """An optional dependency (an extra such as ``ndo_pin[dask]``) that is not installed."""


class UnknownRobotError(NdoError, KeyError):
    """A model name that is neither bundled nor known to example-robot-data."""

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0]) if self.args else ""


class NdoWarning(UserWarning):
    """A model that real published or identified robots have but physics frowns on (a zero
    principal moment, the triangle inequality violated): loaded, with the link and the
    amount named. ``load_model(..., strict=True)`` raises instead."""
