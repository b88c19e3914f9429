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
# # The observer in a Franka's 1 kHz loop, watched live (franky-sim)
#
# Everything so far ran after the fact. Here the estimator runs inside the control loop of
# a Franka FR3, through the same client stack as a real arm: franky (libfranka) talks to
# **franky-sim**, a server that speaks libfranka's network protocol and simulates the arm in
# MuJoCo at 1 kHz (joint damping, rotor inertia, dry friction). The server runs in its own
# process, **in real time or slower**: each motion takes at least as long as it would on the
# robot (about 12 s of excitation and 8 s of watching). It runs in lockstep with the client:
# it waits for the answer to each state before it steps. A slow machine then stretches the
# wall time but leaves every number below unchanged (`docs/live.md`).
#
# The steps: excite the arm and identify it from what the loop recorded, then hold a pose
# while the simulator pushes the arm, with the meshcat page showing the arm and the
# estimated tip force as it happens; last, f̂ against the torque the pushes applied (Jᵀ F,
# reported by the simulator).

# %%
import tempfile
from pathlib import Path

import matplotlib
import numpy as np
from IPython.display import Image, display
from matplotlib.figure import Figure

import ndo_pin
from ndo_pin.live import LiveEstimator
from ndo_pin.live.excitation import excitation_waypoints
from ndo_pin.live.franka import Franka
from ndo_pin.live.pushes import Push, SimSpec
from ndo_pin.live.simserver import TORQUE_DELAY, SimServer
from ndo_pin.live.view import LiveView

matplotlib.rcParams["figure.dpi"] = 90
out = Path(tempfile.mkdtemp(prefix="ndo-live-"))
sim = SimServer(SimSpec(), truth=out / "truth.jsonl").start()  # closed in the last cell
arm = Franka(sim.host, torque_delay=TORQUE_DELAY)  # franky-sim reports tau_J a cycle late
urdf = out / "fr3.urdf"
urdf.write_text(arm.urdf, encoding="utf-8")  # the robot's own URDF (model_urdf)
nominal = ndo_pin.load_model(urdf)
print(f"franky-sim at {sim.host}; {nominal.name}: {nominal.nv} joints")

# %% [markdown]
# ## Excite and identify
#
# The URDF is not the simulated arm (nor is a vendor's URDF the real one): it has no hand,
# no rotor inertia and no friction. Eight seeded waypoints within half of every joint's
# range, kept clear of the floor, driven by franky's own trajectory generator at half speed;
# the estimator records every cycle, and `identify` takes that log as it is.

# %%
K = 45.0  # momentum observer gain [1/s]
points = excitation_waypoints(nominal, arm.pose(), 8, fraction=0.5, seed=1)
recorder = LiveEstimator(ndo_pin.MomentumObserver(nominal, K), capacity=60_000)
report = arm.excite(recorder, points, relative_dynamics_factor=0.5)
excitation = recorder.finish().log
found = ndo_pin.identify(nominal, excitation)
fit, urdf_fit = np.array(found.report.rms_fit), np.array(found.report.rms_fit_nominal)
gap = np.max(np.diff(excitation.t)) * 1e3  # [ms]: 1 when no cycle was lost
print(f"{report.cycles} cycles ({excitation.duration:.1f} s), largest gap {gap:.0f} ms")
print("torque RMS not explained [N·m], URDF:      ", urdf_fit.round(3))
print("torque RMS not explained [N·m], identified:", fit.round(3))
assert report.cycles == len(excitation) and gap < 1.1  # lockstep: no cycle lost
assert np.all(fit < 0.5 * urdf_fit + 0.02) and fit.max() < 0.3

# %% [markdown]
# ## Watch the arm being pushed
#
# The live page draws the arm and f̂ as the equivalent force at the flange, from another
# process at 30 Hz: the control loop only writes its latest sample into shared memory (no
# allocation, no lock), so the page never delays it. `view.watch(estimator)` is the
# estimator with that write added to each step. Three pushes of 15–20 N on links 4, 5 and 7
# arrive during an 8 s hold.

# %%
view = LiveView(urdf)  # closed in the last cell
now = arm.robot.state.time.to_msec() * 1e-3  # the robot's clock [s]
pushes = [
    Push("link5", (18.0, 0.0, 0.0), now + 2.0, 0.5),
    Push("link7", (0.0, -15.0, 0.0), now + 4.0, 0.5),
    Push("link4", (-14.0, 14.0, 0.0), now + 6.0, 0.5),
]
sim.schedule(pushes)
observer = ndo_pin.MomentumObserver(found.model, K, friction=found.friction)
watcher = LiveEstimator(observer, capacity=60_000)
hold = arm.hold(view.watch(watcher), 8.0)
watched = watcher.finish()
frames = view.frames()
print(f"held {hold.cycles} cycles; the page drew {frames.frames} frames at {frames.rate_hz:.0f} Hz")
assert hold.cycles == len(watched.log) and frames.rate_hz >= 20.0
view.jupyter_cell(height=420)  # the live page (a browser on this machine reaches 127.0.0.1)

# %% [markdown]
# ## f̂ against the applied torque
#
# The simulator reports Jᵀ F of each push at every step it acted, on the robot's clock, so
# the two curves need no alignment. f̂ is tared by its mean over the 0.3 s before each push.

# %%
t, f_hat = watched.log.t, watched.estimate.f_hat
truth = sim.truth()
applied = truth.torque(t)
errors = []
for push in truth.pushes:
    before = (t > push.start - 0.3) & (t < push.start - 0.01)
    inside = (t >= push.start + 0.1) & (t <= push.end)  # after the observer's rise (1/K)
    mean_applied = applied[inside].mean(axis=0)
    mean_estimate = (f_hat[inside] - f_hat[before].mean(axis=0)).mean(axis=0)
    errors.append(np.linalg.norm(mean_estimate - mean_applied) / np.linalg.norm(mean_applied))
print("push on", [p.body for p in truth.pushes], "estimated within",
      [f"{e:.0%}" for e in errors], "of Jᵀ F")  # fmt: skip
assert len(truth.pushes) == 3 and max(errors) < 0.2

figure = Figure(figsize=(9, 5.5))
axes = figure.subplots(4, 1, sharex=True)
for ax, joint in zip(axes, (0, 1, 3, 5), strict=True):
    ax.plot(t - t[0], applied[:, joint], color="#222222", label="applied Jᵀ F")
    ax.plot(t - t[0], f_hat[:, joint] - f_hat[: 500, joint].mean(), color="#17becf",
            label="f̂ (tared)")  # fmt: skip
    ax.set_ylabel(f"joint {joint + 1}\n[N·m]")
axes[0].legend(loc="upper right", ncol=2)
axes[-1].set_xlabel("time in the hold [s]")
figure.savefig(out / "pushes.png", bbox_inches="tight")
display(Image(out / "pushes.png"))

# %% [markdown]
# Within 20 % of the applied torque, live, with a model identified from 12 s of the robot's
# own motion. What a real arm adds: a real-time kernel (franky's `RealtimeConfig.Enforce`),
# the network to the controller, and the robot's own safety reflexes, which abort a motion
# whose cycle is late; the timing of the callback is measured by `python -m ndo_pin bench`.

# %%
view.close()
sim.close()
