"""Batch estimation: an observer run over a whole joint log (``estimate`` → ``Estimate``)."""

from ndo_pin.estimation.batch import CHUNK, estimate, estimate_chunks
from ndo_pin.estimation.result import Estimate, observer_settings

__all__ = ["CHUNK", "Estimate", "estimate", "estimate_chunks", "observer_settings"]
