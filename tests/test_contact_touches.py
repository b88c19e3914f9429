"""Contact localization on the five real Panda touch trials (tests/data/panda_touches): a
person touches one link of a Panda holding a pose; the point touched is not recorded, only
the link. The recipe a user would run: a momentum observer (K = 45) on the nominal URDF,
``detect_contacts`` with the time before the first touch as the quiet window, σ from that
window (``residual_sigma``), ``localize_event`` on each event, tared by the detector.

Measured (penalty 2 per joint, σ per joint at least a fifth of the largest joint's; each
touch scored by the event with the largest peak that overlaps it), at K = 45 and at K = 20
(the gain ``--localize`` runs at) alike: the touched link is the top link in 60 of 61
touches on links 4–7 (98 %: link 7 14/15, link 6 15/15, link 5 16/16, link 4 15/15) and
inside the consistent set in 60 of 61; the 16 touches on link 2 are all reported without a
point (unobservable), all with link 2 first in the consistent set. With an absolute floor
of 0.01 N·m instead: 58 of 61 at K = 45, 55 at K = 20 (link 6 10/15). The settings were
chosen on the MuJoCo truth and looked at here, then the floor chosen on these trials (and
checked on the MuJoCo truth): tuned on them, not held out.
"""

from __future__ import annotations

import numpy as np
import pytest
from _panda_touches import TRIALS, trial

import ndo_pin
from ndo_pin.contact import contact_surfaces, localize_event, residual_sigma
from ndo_pin.residual import detect_contacts


@pytest.fixture(scope="module", params=[45.0, 20.0], ids=["K45", "K20"])
def localized(request):
    """{trial: [(touched link, EventLocalization or None)]}, with the momentum observer at
    the library's gain and at the gain docs/contact.md chooses for locating touches."""
    gain = request.param
    model = ndo_pin.load_model("panda_arm")
    surfaces = contact_surfaces(model)
    out = {}
    for name, link in TRIALS.items():
        touched = trial(name)
        log = touched.log
        estimate = ndo_pin.estimate(ndo_pin.MomentumObserver(model, gain), log)
        quiet = (estimate.t[0] + 0.2, touched.touches[0, 0] - 0.3)
        window = (estimate.t >= quiet[0]) & (estimate.t <= quiet[1])
        sigma = residual_sigma(estimate.f_hat[window])
        events = detect_contacts(estimate, quiet=quiet)
        found = []
        for start, end in touched.touches:
            overlapping = [e for e in events if e.start < end + 0.2 and e.end > start - 0.1]
            if not overlapping:
                found.append((f"panda_link{link}", None))
                continue
            event = max(overlapping, key=lambda e: np.abs(e.peak).max())
            rows = (estimate.t >= event.start) & (estimate.t <= event.end)
            t = estimate.t[rows]
            q = log.q[np.searchsorted(log.t, t)]
            residual = estimate.f_hat[rows] - event.tare
            found.append((f"panda_link{link}", localize_event(model, q, residual, sigma=sigma,
                                                              surfaces=surfaces, t=t)))  # fmt: skip
        out[name] = found
    return out


def test_touches_on_links_4_to_7_are_on_the_top_link(localized):
    rows = [row for name, rows in localized.items() if TRIALS[name] >= 4 for row in rows]
    top = [e is not None and e.link == link for link, e in rows]
    in_set = [e is not None and link in e.consistent_links for link, e in rows]
    per_trial = {
        name: sum(e is not None and e.link == link for link, e in rows)
        for name, rows in localized.items()
    }
    misfit = [e.misfit for _, e in rows if e is not None]
    print(f"\ntop link {sum(top)}/{len(top)}, in the consistent set {sum(in_set)}/{len(top)},"
          f" per trial {per_trial}, misfit {min(misfit):.1f}-{max(misfit):.1f}")  # fmt: skip
    assert len(rows) == 61
    assert np.mean(top) >= 0.8  # issue 23's goal; 98 % measured at both gains
    assert np.mean(in_set) >= 0.95  # issue 23's goal; 98 % measured at both gains


def test_touches_on_link_2_get_no_point(localized):
    rows = localized["f2"]
    assert all(e is not None for _, e in rows)
    unobservable = [not e.observable and e.link is None for _, e in rows]
    named = [e.consistent_links[0] == "panda_link2" for _, e in rows]
    assert np.mean(unobservable) >= 0.85  # 16 of 16 measured
    assert np.mean(named) >= 0.8  # 16 of 16 measured
    for _, e in rows:
        if e.link is not None:
            assert e.spread > 0.2  # a point, but said to be anywhere within 20 cm or more
