"""Choosing the NDO's gain: ``design_gain`` (an SDP checked by ``certify``) and ``bandwidth``."""

from ndo_pin.gain.bandwidth import Bandwidth, bandwidth
from ndo_pin.gain.design import SHAPES, GainDesign, design_gain

__all__ = ["SHAPES", "Bandwidth", "GainDesign", "bandwidth", "design_gain"]
