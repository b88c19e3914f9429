"""Choosing the NDO's gain: ``design_gain`` (an SDP checked by ``certify``) and ``bandwidth``."""

from ndo_pin.gain.design import SHAPES, GainDesign, design_gain

__all__ = ["SHAPES", "GainDesign", "design_gain"]
