# ---
# jupyter:
#   jupytext:
#     formats: ipynb,py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # Watching the arm in meshcat: motion and tip trajectories
#
# The paper shows its tip trajectories (Figs. 5 and 8) as flat plots. Here the same runs are
# drawn in 3D with [meshcat](https://github.com/meshcat-dev/meshcat-python), through
# Pinocchio's `MeshcatVisualizer`: the arm controlled **with** the NDO, a grey ghost of the
# arm **without** it, and three tip paths — desired, with NDO, without NDO — as coloured
# tubes with a legend.
#
# `ndo_pin.viz.Scene` records everything it draws, so a scene can always be written as a
# **self-contained HTML page** (viewer script and scene inlined: it opens offline in any
# browser) or shown inline here. With `Scene(live=True)` it also streams to a meshcat server
# on 127.0.0.1, which the `with` block stops. Nothing in this notebook waits for a browser,
# so it runs unattended in CI.

# %%
import shutil
import tempfile
from pathlib import Path

import numpy as np
from IPython.display import Image, display

import ndo_pin.sim as sim
from ndo_pin.reproduction import run_case
from ndo_pin.reproduction.pages import write_case_pages
from ndo_pin.viz import PALETTE, Scene, load_visual
from ndo_pin.viz.browser import find_chromium, screenshot
from ndo_pin.viz.forces import equivalent_tip_force

out = Path(tempfile.mkdtemp(prefix="ndo-viz-"))

# %% [markdown]
# ## The arm and a configuration
#
# `load_visual` takes what `ndo_pin.load_model` takes and adds the shapes a viewer draws:
# the bundled arm's URDF `<visual>` elements (a base, three links, a tip sphere), or an
# example-robot-data robot's meshes.

# %%
arm = load_visual("arm3r")
print([obj.name for obj in arm.visual_model.geometryObjects])
ur5 = load_visual("ur5")
meshes = [Path(obj.meshPath).name for obj in ur5.visual_model.geometryObjects]
print(f"ur5: {len(meshes)} meshes, e.g. {meshes[:3]}")

# %% [markdown]
# One configuration: q₂ = 0.6 rad raises link 2, q₃ = −1.4 rad folds link 3 down — the centre
# of the reference motion of both cases. The scene shows inline as an `<iframe>` holding the
# whole page (drag to orbit, scroll to zoom).

# %%
scene = Scene()
scene.add_robot("arm3r", "arm", label="arm3r")
scene.display([0.0, 0.6, -1.4], "arm")
scene.jupyter_cell(height=360, title="arm3r at q = (0, 0.6, −1.4) rad")

# %% [markdown]
# ## A short run of case 2 and its tip paths
#
# Case 2 (friction in every joint and an unknown 2 kg payload) for 4 s, with and without
# compensation — the same `run_case` that `python -m ndo_pin reproduce` runs for 10 s.

# %%
case = run_case(sim.FRICTION_PAYLOAD, duration=4.0)
with_ndo, without = case.with_ndo, case.without
print(case.scenario.title)
misses = {}
for label, run in (("with NDO", with_ndo), ("without NDO", without)):
    miss = np.linalg.norm(run.tip - run.tip_desired, axis=1)
    rms = np.sqrt(np.mean(miss[1000:] ** 2))
    print(f"{label:12} tip error after 1 s: RMS {1e3 * rms:6.1f} mm")
    misses[label] = rms
assert misses["without NDO"] > 10 * misses["with NDO"]  # the NDO keeps the tip on its path

# %% [markdown]
# The scene: the arm with the NDO solid, the arm without it as a see-through ghost, the
# three tip paths in the fixed colours of `PALETTE`, a marker riding each actual path, and
# the disturbance as a force at the tip: f_dis (true) and f̂ (estimated) are joint torques;
# the force F with Jᵀ F = f closest to each is what `equivalent_tip_force` draws (for the
# payload alone, held still, it would be its weight, (0, 0, −19.6) N).

# %%
print(PALETTE)
true_force = equivalent_tip_force(arm.model, with_ndo.q, with_ndo.f_dis)
estimated_force = equivalent_tip_force(arm.model, with_ndo.q, with_ndo.f_hat)
print("mean true tip force [N]:     ", true_force[1000:].mean(axis=0).round(1))
print("mean estimated tip force [N]:", estimated_force[1000:].mean(axis=0).round(1))

motion = Scene()
motion.add_robot(arm, "with", label="arm with NDO")
motion.add_robot(arm, "without", label="arm without NDO", color="#8a9099", opacity=0.35)
motion.add_path("desired", with_ndo.tip_desired)
motion.add_path("with NDO", with_ndo.tip)
motion.add_path("without NDO", without.tip)
frames = motion.animate(
    with_ndo.time,
    {"with": with_ndo.q, "without": without.q},
    markers={"with NDO": with_ndo.tip, "without NDO": without.tip},
    arrows={
        "true f_dis as tip force": (with_ndo.tip, true_force),
        "estimated f̂ as tip force": (with_ndo.tip, estimated_force),
    },
    fps=20.0,
)
print(f"{frames} key frames; legend: {[entry.label for entry in motion.legend]}")
motion.jupyter_cell(height=480, title=case.scenario.title)

# %% [markdown]
# The play button and the slider in the legend column drive the animation.
#
# ## The offline pages of `reproduce`
#
# `write_case_pages` is the writer `reproduce` calls: one `<case>.html` per case, the
# arrangement above with the legend and a clock. The page opens in any browser from disk;
# `page.html#t=2.5` opens it paused at 2.5 s.

# %%
(page,) = write_case_pages({"friction_payload": case}, [], out)
print(page.name, f"{page.stat().st_size / 1e6:.2f} MB")

# %% [markdown]
# Where Chromium is installed, `ndo_pin.viz.browser.screenshot` renders such a page headless
# (WebGL in SwiftShader, no GPU) — the machinery of the browser test and of the README's
# picture.

# %%
if find_chromium() is not None:
    png = screenshot(page, out / "friction_payload.png", time=3.0, size=(900, 560))
    display(Image(filename=str(png)))
else:
    print("no Chromium here: open", page, "in a browser instead")

# %% [markdown]
# ## The live viewer
#
# `Scene(live=True)` starts meshcat's server in its own process, listening on 127.0.0.1
# only, and streams every command to it; open `scene.url` in a browser on the same machine
# (from a remote machine: `ssh -L 7000:127.0.0.1:7000 host`). Leaving the `with` block (or
# `close()`) stops the server process; what was drawn stays recorded, so the page can still
# be written.

# %%
with Scene(live=True) as live:
    live.add_robot(arm, "arm", label="arm3r")
    live.add_path("desired", with_ndo.tip_desired)
    live.animate(with_ndo.time, with_ndo.q, fps=20.0)
    print("live viewer at", live.url)
    display(live.jupyter_cell(height=360))  # an <iframe> of the live viewer
print("after the with block, url =", live.url)  # None: the server process is gone
print("page written after closing:", live.save_html(out / "live_copy.html").name)

# %% [markdown]
# The pages and pictures of this notebook went to a temporary folder; remove it.

# %%
shutil.rmtree(out)
