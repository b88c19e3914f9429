# ---
# jupyter:
#   jupytext:
#     formats: ipynb,py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
#       format_version: '1.3'
#       jupytext_version: 1.19.8
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # Where was it touched, and how hard?
#
# The contact detector says *that* the arm was touched and bounds *which joint*. The
# residual says more: a force F at a point p of link i reaches the joints as
# r = J_p(q)ᵀ F, and only a few points of the arm's surface, with a force inside a friction
# cone about the inward normal, explain a given r. `ndo_pin.contact` samples the collision
# meshes of the URDF into candidate points and finds the one that explains the event's
# residual best (the contact particle filter of Manuelli & Tedrake, IROS 2016, in spirit),
# with the set of candidates consistent with the noise. `detect_contacts(..., localize=True)`
# does it for a log, `LiveEstimator(localize=True)` in a control loop.
#
# First the FR3 of franky-sim (MuJoCo behind libfranka's protocol, real time) held still
# and pushed at points of its surface, localized live; then five real touches on a Panda.

# %%
import gzip
import tempfile
import warnings
from pathlib import Path

import numpy as np
from IPython.display import HTML, display

import ndo_pin
from ndo_pin.live import LiveEstimator
from ndo_pin.live.franka import Franka
from ndo_pin.live.localizing import prepare_localizing, surfaces_for
from ndo_pin.live.pushes import SimSpec
from ndo_pin.live.simserver import TORQUE_DELAY, SimServer
from ndo_pin.live.surface_pushes import body_of, surface_pushes
from ndo_pin.logs import JointLog
from ndo_pin.residual.detector import ContactDetector
from ndo_pin.viz.inline import static_iframe
from ndo_pin.viz.log_page import log_page

out = Path(tempfile.mkdtemp(prefix="ndo-touched-"))
sim = SimServer(SimSpec(), truth=out / "truth.jsonl").start()  # closed below
arm = Franka(sim.host, torque_delay=TORQUE_DELAY)
urdf = out / "fr3.urdf"
urdf.write_text(arm.urdf, encoding="utf-8")  # the robot's own URDF: no meshes in it
model = ndo_pin.load_model(urdf)
geometry, surfaces = surfaces_for(model)  # franky-sim's FR3 meshes, same kinematics
print(f"{len(surfaces)} candidate points on {', '.join(surfaces.links)}")

# %% [markdown]
# ## Pushed in MuJoCo, localized live
#
# Six pushes of 15–25 N, 1.2 s apart (the held arm takes about a second to settle after a
# push), each at a random candidate of link 5, 6, 7 or the hand that a pusher can reach,
# inside the friction cone (μ = 0.5) about the point's inward normal. The estimator runs
# the momentum observer on the URDF (not identified), the detector learns its thresholds in
# the first second, and during each event a `ContactTracker` follows the contact; the
# event's summary is computed once the event has ended, outside the control loop.

# %%
prepare_localizing(model)  # the tracker's pieces made now, not while the quiet window runs
now = arm.robot.state.time.to_msec() * 1e-3  # the robot's clock
pushes = surface_pushes(6, geometry, surfaces, arm.pose(), start=now + 2.0, spacing=1.2,
                        duration=(0.3, 0.4), force=(15.0, 25.0),
                        bodies=("link5", "link6", "link7", "hand"), seed=2)  # fmt: skip
sim.schedule(pushes)
detector = ContactDetector(7, quiet=(now + 0.25, now + 1.25), threshold=1.0,
                           joint_names=tuple(model.names[1:]))  # fmt: skip
estimator = LiveEstimator(ndo_pin.MomentumObserver(model, 45.0), capacity=12_000,
                          detector=detector, localize=True)  # fmt: skip
arm.hold(estimator, 2.0 + 6 * 1.2 + 1.0)
result = estimator.finish()
truth = [p for p in sim.truth().pushes if p.start >= now]
sim.close()

rows = []
for push in truth:
    (c,) = [c for c in result.contacts if push.start - 0.01 <= c.start <= push.end] or [None]
    if c is None:
        print(f"pushed {push.body:<5}  not detected (|Jᵀ F| at most {abs(push.tau).max():.1f} N·m)")
        continue
    error = np.linalg.norm(c.point - push.point)
    force = np.linalg.norm(c.force) / np.linalg.norm(push.force) - 1.0
    rows.append((push.body, c.link, error, force))
    print(f"pushed {push.body:<5}  found on {c.link:<10}  point off {100 * error:4.1f} cm,"
          f" force {100 * force:+5.1f} %, consistent set {100 * c.spread:4.1f} cm")  # fmt: skip
right = sum(body_of(link) == body for body, link, _, _ in rows)
median = np.median([error for *_, error, _ in rows])
print(f"{len(rows)} of 6 detected, {right} of them on the pushed link; point error median"
      f" {100 * median:.1f} cm")  # fmt: skip
assert len(rows) >= 5 and right >= len(rows) - 1 and median < 0.03

# %% [markdown]
# The residual comes from the URDF, not from the simulated arm (no joint damping, no rotor
# inertia, no dry friction, which franky-sim has), and the held arm gives way a little
# under each push: the force comes out 0–20 % low and the point within a few centimetres.
# The consistent set is drawn with the noise measured in the quiet second, which a
# noise-free simulator makes tiny: here it says little about that model error. A push
# close to a joint can be named on the neighbouring link.
#
# The page replays the hold: the arm with the FR3's meshes, f̂ as a tip force, and for each
# event the estimated force at its point with the consistent candidates as amber dots.

# %%
page = log_page(model, result.log, result.estimate.f_hat, out / "pushed.html",
                contacts=result.contacts, fps=10.0)  # fmt: skip
display(HTML(static_iframe(page.read_text(encoding="utf-8"), height=480)))

# %% [markdown]
# ## Real touches on a Panda
#
# Five trials of a person touching one link of a Panda that holds its pose
# (tests/data/panda_touches, MIT licence; Song et al., arXiv:2508.12435): the link-side
# torque sensors at 200 Hz, every second row a repeat. `JointLog.read_csv` reads the
# recording's own columns through a column map; the fingerless Panda of example-robot-data
# gives the model and its collision meshes. The time before the glove's first touch is the
# quiet window.

# %%
folders = (Path.cwd(), *Path.cwd().parents)  # the notebook runs in the checkout's notebooks/
data = next(p / "tests" / "data" / "panda_touches" for p in folders
            if (p / "tests" / "data" / "panda_touches").is_dir())  # fmt: skip
joints = [f"panda_joint{i}" for i in range(1, 8)]
columns = {"t": "time", "label": "label"}
for i, joint in enumerate(joints):
    columns |= {f"q_{joint}": f"q{i}", f"dq_{joint}": f"dq{i}", f"tau_{joint}": f"tau_J{i}"}
panda = ndo_pin.load_model("panda_arm")
touched = {"a4": 7, "b6": 6, "c2": 5, "d3": 4, "f2": 2}  # the trial's link (its README)
found = {}
for name, link in touched.items():
    csv = out / f"{name}.csv"
    csv.write_bytes(gzip.decompress((data / f"{name}.csv.gz").read_bytes()))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the repeated rows are dropped and counted
        log = JointLog.read_csv(csv, columns=columns)
    estimate = ndo_pin.estimate(ndo_pin.MomentumObserver(panda, 45.0), log)
    first = log.t[np.asarray(log.labels, dtype=float) > 0.5][0]  # the glove's first touch
    quiet = (log.t[0] + 0.2, first - 0.3)  # tare, thresholds and σ from before it
    found[name] = ndo_pin.detect_contacts(estimate, model=panda, log=log, quiet=quiet,
                                          localize=True)  # fmt: skip
    links = [c.link or "beyond" for c in found[name]]
    top = sum(c.link == f"panda_link{link}" for c in found[name])
    print(f"{name}: link {link}, {len(links)} events, top link right in {top}:"
          f" {', '.join(sorted(set(links)))}")  # fmt: skip

# %%
distal = [(c, link) for name, link in touched.items() if link >= 4 for c in found[name]]
top = np.mean([c.link == f"panda_link{link}" for c, link in distal])
inside = np.mean([f"panda_link{link}" in c.localization.consistent_links for c, link in distal])
beyond_3 = {*(f"panda_link{i}" for i in range(4, 8)), "panda_hand"}
base = [c for c in found["f2"] if c.link in beyond_3]
print(f"links 4–7: the touched link on top in {100 * top:.0f} % of {len(distal)} touches,"
      f" inside the consistent set in {100 * inside:.0f} %; link 2: {len(base)} of"
      f" {len(found['f2'])} placed on links 4–7")  # fmt: skip
assert top >= 0.95 and inside >= 0.95 and len(base) == 0  # 98 %, 98 %, 0 of 16

# %% [markdown]
# Near the base the joints above the touched link see too little of a push to place it: a
# touch on link 2 loads joints 1 and 2 only, and the two torques cannot fix a point, a
# direction and a magnitude. Such a touch is reported as beyond point localization (no
# link, no point) rather than given a confident point on the wrong link: all 16 here.
# `docs/live.md` gives the command-line version (`live --sim --sim-pushes 3 --localize`,
# `estimate --contacts --localize`) and what contacts.csv holds.
