"""Where each contact event was: ``ndo_pin.contact.localize_event`` run over its samples.

``detect_contacts(..., localize=True)`` hands every event here: the samples from the event's
start to its end, q from the log (the sample nearest each estimate's time), the residual
tared as the detector tared it (f̂ − μ), and the residual's noise per joint measured in the
quiet window (its standard deviation about the window's trend line, at least a fifth of the
largest joint's: ``ndo_pin.contact.residual_sigma``). The event's ``Contact`` then carries the
link, the point, the force at the residual's peak, the misfit and the spread (``localized``);
the live loop's tracker (``ndo_pin.live.localizing``) fills the same fields through
``localized``.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from typing import Any

import numpy as np
import pinocchio as pin

from ndo_pin.errors import InvalidInputError
from ndo_pin.logs import JointLog, configuration
from ndo_pin.residual.event import Contact

__all__ = [
    "localize_contacts",
    "localized",
    "quiet_noise",
    "quiet_span",
    "where_text",
]


def quiet_noise(t: np.ndarray, f_hat: np.ndarray, window: tuple[float, float]) -> np.ndarray:
    """σ per joint [N·m], (nv,): f̂'s standard deviation about its trend line over
    ``window`` (t0, t1) [s] (a slow drift is no noise), at least the contact package's floor
    (``ndo_pin.contact.residual_sigma``: a fifth of the largest joint's, 0.005 N·m at least).

    Raises:
        InvalidInputError: fewer than 3 samples in the window.
    """
    from ndo_pin.contact import residual_sigma

    inside = (t >= window[0]) & (t <= window[1])
    if np.count_nonzero(inside) < 3:
        raise InvalidInputError(
            f"expected at least 3 samples in the quiet window {window!r} [s] for the noise,"
            f" got {int(np.count_nonzero(inside))}"
        )
    u, x = t[inside] - t[inside][0], f_hat[inside]
    design = np.column_stack([np.ones_like(u), u])
    coefficients, *_ = np.linalg.lstsq(design, x, rcond=None)
    return residual_sigma(x - design @ coefficients)


def localized(contact: Contact, found: Any) -> Contact:
    """``contact`` with the fields of an ``EventLocalization`` (link, point, force, misfit,
    spread, localization)."""
    return dataclasses.replace(
        contact,
        link=found.link,
        point=np.asarray(found.point, dtype=float),
        force=np.asarray(found.force, dtype=float),
        misfit=float(found.misfit),
        spread=float(found.spread),
        localization=found,
    )


def localize_contacts(
    model: pin.Model,
    log: JointLog,
    t: np.ndarray,
    f_hat: np.ndarray,
    events: Sequence[Contact],
    sigma: np.ndarray | None,
    surfaces: Any = None,
) -> list[Contact]:
    """Each event of ``events`` localized on the arm's surfaces (module docstring).

    Args:
        model: the robot (its surfaces: ``ndo_pin.contact.contact_surfaces``).
        log: the joint log the estimate came from (already in the model's joint order).
        t: the estimate's times [s], (N,); f_hat: the estimate [N·m], (N, nv).
        events: the detector's events on that estimate.
        sigma: the residual's noise per joint [N·m], (nv,), or None for the default.
        surfaces: the candidate points (``ContactSurfaces``); the model's own if None.

    Raises:
        NdoError: the model's geometry cannot be resolved (from ``ndo_pin.contact``).
    """
    from ndo_pin.contact import contact_surfaces, localize_event

    if not events:
        return []
    if surfaces is None:
        surfaces = contact_surfaces(model)
    positions = configuration(model, log.q)
    found = []
    for event in events:
        first = int(np.searchsorted(t, event.start))
        last = int(np.searchsorted(t, event.end, side="right"))
        rows = slice(first, max(last, first + 1))
        nearest = np.clip(np.searchsorted(log.t, t[rows]), 0, len(log) - 1)
        before = np.clip(nearest - 1, 0, len(log) - 1)
        closer = np.abs(log.t[before] - t[rows]) < np.abs(log.t[nearest] - t[rows])
        nearest = np.where(closer, before, nearest)
        residual = f_hat[rows] - (event.tare if event.tare.size else 0.0)
        result = localize_event(
            model, positions[nearest], residual, sigma=sigma, surfaces=surfaces, t=t[rows]
        )
        found.append(localized(event, result))
    return found


def quiet_span(
    quiet: float | tuple[float, float] | None, t: np.ndarray
) -> tuple[float, float] | None:
    """The quiet window as (t0, t1) [s] of the estimate (a duration counts from t[0]);
    None without one (fixed thresholds)."""
    if quiet is None:
        return None
    if not isinstance(quiet, tuple | list):
        return (float(t[0]), float(t[0]) + float(quiet))
    return (float(quiet[0]), float(quiet[1]))


def where_text(contact: Contact) -> str:
    """``on fr3_link5 at (0.412, -0.031, 0.655) m, 14.2 N, spread 1.2 cm`` for a localized
    contact (what ``estimate --contacts --localize`` and ``live --localize`` print)."""
    if contact.link is None:
        return "beyond point localization (the joints above it cannot see where)"
    x, y, z = contact.point
    force = float(np.linalg.norm(contact.force))
    return (
        f"on {contact.link} at ({x:.3f}, {y:.3f}, {z:.3f}) m, {force:.1f} N,"
        f" spread {100 * contact.spread:.1f} cm"
    )
