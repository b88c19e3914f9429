"""Robot models: the bundled paper arm, URDF loading and physical validation."""

from ndo_pin.models.loading import REDUCED_MODELS, load_model
from ndo_pin.models.reduce import PANDA_FINGER_JOINTS
from ndo_pin.models.source import as_model
from ndo_pin.models.urdf_tree import MAX_DEPTH, MAX_LINKS, MAX_URDF_BYTES
from ndo_pin.models.validation import MAX_DOF

__all__ = [
    "MAX_DEPTH",
    "MAX_DOF",
    "MAX_LINKS",
    "MAX_URDF_BYTES",
    "PANDA_FINGER_JOINTS",
    "REDUCED_MODELS",
    "as_model",
    "load_model",
]
