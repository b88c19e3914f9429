"""ndo_pin: nonlinear disturbance observers for robot manipulators, on Pinocchio.

``dynamics``, ``live`` and ``study`` are subpackages exposed as namespaces:
``ndo_pin.study.run_study`` and ``ndo_pin.live.LiveEstimator`` work after ``import ndo_pin`` alone.
"""

from ndo_pin import dynamics, live, study
from ndo_pin.certify import Certificate, certify
from ndo_pin.errors import (
    GainError,
    IdentificationError,
    InvalidInputError,
    LogError,
    LogNotFoundError,
    ModelError,
    ModelNotFoundError,
    NdoError,
    NdoWarning,
    UnknownRobotError,
    UrdfError,
)
from ndo_pin.estimation import Estimate, estimate
from ndo_pin.friction import JointFriction
from ndo_pin.gain import Bandwidth, GainDesign, bandwidth, design_gain
from ndo_pin.identification import Identification, IdentificationReport, identify
from ndo_pin.logs import JointLog
from ndo_pin.logs.drive_gains import DriveGains
from ndo_pin.models.arm3r import Arm3RParameters, arm3r_urdf
from ndo_pin.models.loading import load_model
from ndo_pin.observers.base import DisturbanceObserver
from ndo_pin.observers.filtered import FilteredDynamicsObserver
from ndo_pin.observers.kalman import KalmanDisturbanceObserver
from ndo_pin.observers.linear_dob import LinearDisturbanceObserver
from ndo_pin.observers.momentum import MomentumObserver
from ndo_pin.observers.nonlinear import NonlinearDisturbanceObserver
from ndo_pin.observers.sliding_mode import SlidingModeObserver
from ndo_pin.residual import (
    Contact,
    PayloadEstimate,
    PoorExcitationWarning,
    calibrate_drive_gains,
    detect_contacts,
    estimate_payload,
)
from ndo_pin.wrench import WrenchEstimate, estimate_wrench

__version__ = "0.2.0"

__all__ = [
    "Arm3RParameters",
    "Bandwidth",
    "Certificate",
    "Contact",
    "DisturbanceObserver",
    "DriveGains",
    "Estimate",
    "FilteredDynamicsObserver",
    "GainDesign",
    "GainError",
    "Identification",
    "IdentificationError",
    "IdentificationReport",
    "InvalidInputError",
    "JointFriction",
    "JointLog",
    "KalmanDisturbanceObserver",
    "LinearDisturbanceObserver",
    "LogError",
    "LogNotFoundError",
    "ModelError",
    "ModelNotFoundError",
    "MomentumObserver",
    "NdoError",
    "NdoWarning",
    "NonlinearDisturbanceObserver",
    "PayloadEstimate",
    "PoorExcitationWarning",
    "SlidingModeObserver",
    "UnknownRobotError",
    "UrdfError",
    "WrenchEstimate",
    "arm3r_urdf",
    "bandwidth",
    "calibrate_drive_gains",
    "certify",
    "design_gain",
    "detect_contacts",
    "dynamics",
    "estimate",
    "estimate_payload",
    "estimate_wrench",
    "identify",
    "live",
    "load_model",
    "study",
]
