"""``as_model``: the one way every public function turns its model argument into a model."""

from __future__ import annotations

import os

import pinocchio as pin

from ndo_pin.errors import InvalidInputError
from ndo_pin.models.loading import load_model
from ndo_pin.models.validation import check_limits, check_size

__all__ = ["as_model"]


def as_model(source: str | os.PathLike | pin.Model) -> pin.Model:
    """A ``pinocchio.Model`` from anything :func:`ndo_pin.load_model` accepts.

    Args:
        source: a ``pinocchio.Model`` (returned as it is, if nv <= ``MAX_DOF``), a
            bundled or example-robot-data name such as ``"arm3r"`` or ``"panda"``, or a URDF
            path (loaded and validated by ``load_model`` with its defaults).

    Returns:
        The model.

    Raises:
        InvalidInputError: ``source`` is of another type (the message names the type).
        ModelError: a model larger than ``MAX_DOF`` or with a lower joint limit above the
            upper one; or as ``load_model``.
        UrdfError, ModelNotFoundError, UnknownRobotError: as ``load_model``.
    """
    if isinstance(source, pin.Model):
        check_size(source, source.name or "model")
        check_limits(source, source.name or "model")  # samplers draw between the limits
        return source
    if isinstance(source, str | os.PathLike):
        return load_model(source)
    raise InvalidInputError(
        "expected a pinocchio.Model, a robot name or a URDF path as the model, got"
        f" {type(source).__name__} {source!r:.80}"
    )
