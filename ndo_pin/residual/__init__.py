"""What the residual means: the load a robot carries, and where it was touched.

``payload`` (``estimate_payload``: mass, centre of mass, inertia of a rigid load from f̂) and
``contacts`` (``detect_contacts``: events, isolation to a link, the wrench at a frame), the
same events one sample at a time (``ContactDetector``, for a robot's loop); and
``calibrate_drive_gains``: a current-driven arm's torque constants from one known load.
"""

from ndo_pin.residual.contacts import Contact, contact_thresholds, detect_contacts
from ndo_pin.residual.detector import ENDED, NOTHING, STARTED, ContactDetector
from ndo_pin.residual.drive_calibration import calibrate_drive_gains
from ndo_pin.residual.payload import (
    PayloadEstimate,
    PayloadWarning,
    PoorExcitationWarning,
    estimate_payload,
)

__all__ = [
    "ENDED",
    "NOTHING",
    "STARTED",
    "Contact",
    "ContactDetector",
    "PayloadEstimate",
    "PayloadWarning",
    "PoorExcitationWarning",
    "calibrate_drive_gains",
    "contact_thresholds",
    "detect_contacts",
    "estimate_payload",
]
