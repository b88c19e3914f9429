"""Identification of a robot's dynamics from free-motion logs (``identify``).

Modules, one step each: ``regressor`` (τ = W θ), ``filtering`` (q̈ from zero-phase filtered
q̇), ``excitation`` (base parameters, what the data could not tell, ``ExcitationWarning``),
``consistency`` (the physically consistent fit, one SDP), ``velocity_scale`` (v_s from
held-out samples), ``stored`` (checking a file's contents), ``result`` (the result and its
JSON file), ``identify`` (the pipeline).
"""

from ndo_pin.identification.excitation import ExcitationWarning
from ndo_pin.identification.identify import identify
from ndo_pin.identification.result import Identification, IdentificationReport

__all__ = ["ExcitationWarning", "Identification", "IdentificationReport", "identify"]
