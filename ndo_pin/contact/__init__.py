"""Where the arm was touched, and how hard, from the residual alone.

A push at a point p of link i with force F gives the joints r = J_p(q)ᵀ F. ``contact_surfaces``
samples the candidate points of a model's collision geometry; ``localize`` finds the push
(point, force inside a friction cone, the set of points consistent with the noise) for one
sample; ``localize_event`` and ``ContactTracker`` for an event (the contact particle filter
of Manuelli & Tedrake, IROS 2016, in spirit: candidates kept, resampled near the good ones,
the event's samples scored together).
"""

from ndo_pin.contact.event import localize_event
from ndo_pin.contact.localize import localize
from ndo_pin.contact.results import EventLocalization, Localization, SampleTrack, residual_sigma
from ndo_pin.contact.surfaces import ContactSurfaces, contact_surfaces
from ndo_pin.contact.tracker import ContactTracker

__all__ = [
    "ContactSurfaces",
    "ContactTracker",
    "EventLocalization",
    "Localization",
    "SampleTrack",
    "contact_surfaces",
    "localize",
    "localize_event",
    "residual_sigma",
]
