"""Robot models: the bundled paper arm, URDF loading and physical validation."""

from ndo_pin.models.loading import load_model
from ndo_pin.models.source import as_model

__all__ = ["as_model", "load_model"]
