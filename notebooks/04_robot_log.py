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
# # Your robot's log: from a URDF and a log file to an estimate, a plot and a 3D replay
#
# A user has two files: the robot's URDF (here the Franka Panda's, as shipped by
# example-robot-data) and a log of what the arm did (here a ROS 2 bag of
# `sensor_msgs/JointState`). This notebook is the session that turns them into an estimate
# of the joint torques the model does not explain: payloads, contacts, friction.
#
# There is no real Panda here, so the first cell stands in for the robot and its driver:
# it simulates the arm with joint friction, a 1 kg payload picked up at t = 1.5 s and a
# 15 N push down on the hand from 2.2 s to 2.6 s, and records the run the way a driver
# logs it (500 Hz with time-stamp jitter, 19-bit encoders, velocity noise, torque from
# motor current, a few messages published twice). Because the log is simulated, the true
# disturbance is known and every number below is checked against it.

# %%
import json
import tempfile
from pathlib import Path

import example_robot_data
import numpy as np
from IPython.display import Image, display

import ndo_pin
import ndo_pin.sim as sim
from ndo_pin.estimation.figure import estimate_figure
from ndo_pin.logs import read_log, record
from ndo_pin.models.reduce import PANDA_FINGER_JOINTS
from ndo_pin.viz.log_page import log_page

work = Path(tempfile.mkdtemp(prefix="ndo_robot_log_"))

# %% [markdown]
# ## Standing in for the robot: a recorded log
#
# The fingers are locked (the arm alone: 7 joints). Friction has Coulomb levels of about a
# Panda's, regularised over 0.1 rad/s.

# %%
arm = ndo_pin.load_model("panda_arm")
true_friction = ndo_pin.JointFriction(
    [1.5, 1.5, 1.0, 1.0, 0.5, 0.3, 0.2], [0.5, 0.5, 0.4, 0.4, 0.2, 0.1, 0.1], velocity_scale=0.1
)
scenario = sim.Scenario(
    name="panda_log",
    robot=arm,
    friction=true_friction,
    payload=sim.Payload(mass=1.0, frame="panda_hand", attach_time=1.5),
    contacts=(sim.ContactForce("panda_hand", (0.0, 0.0, -15.0, 0.0, 0.0, 0.0), 2.2, 2.6),),
    kp=100.0,
    kd=20.0,
    duration=3.0,
    substeps=4,
)
run = sim.simulate(scenario, compensate=False, observers=[])
driver_log = record(
    run,
    arm,
    rate=500.0,
    jitter=5e-4,
    repeat_probability=0.02,
    encoder_resolution=2 * np.pi / 2**19,
    velocity_noise=0.002,
    torque_constant=2.0,
    current_resolution=1e-3,
    seed=0,
)
driver_log.write_bag(work / "panda_bag", topic="/franka/joint_states", format="mcap")
repeats = int(np.sum(driver_log.labels == "repeat"))
json.dump(true_friction.to_dict(), open(work / "friction.json", "w"))  # for later
print(f"{len(driver_log)} messages, {repeats} of them repeats, in {work / 'panda_bag'}")

# %% [markdown]
# ## The user's session
#
# Load the URDF, locking the fingers the log does not care about, and read the bag.
# Reading drops what a driver gets wrong, counts it and says so: here the repeated
# messages. The samples keep their own time stamps (no resampling).

# %%
urdf = Path(example_robot_data.getModelPath("panda_description/urdf/panda.urdf"))
model = ndo_pin.load_model(
    urdf / "panda_description/urdf/panda.urdf", lock_joints=PANDA_FINGER_JOINTS
)
log = read_log(work / "panda_bag").for_model(model)
dt_ms = np.diff(log.t) * 1e3
print(f"{model.name}: nv = {model.nv}; log: {len(log)} samples over {log.duration:.3f} s")
print(log.cleaning.summary())
print(f"dt [ms]: median {np.median(dt_ms):.1f}, min {dt_ms.min():.1f}, max {dt_ms.max():.1f}")
assert model.nv == 7 and log.cleaning.repeated == repeats > 0
assert len(log) == len(driver_log) - repeats

# %% [markdown]
# ## The estimate
#
# `ndo_pin.estimate` runs an observer over every sample with the same convention as its
# `update` (f̂ at t_k uses the samples up to k and the torque held over [t_k−1, t_k]) and
# gives the same numbers as the per-sample loop, faster. The generalised-momentum observer
# with K = 45 1/s is a good first choice on a 7-joint arm.

# %%
estimate = ndo_pin.estimate(ndo_pin.MomentumObserver(model, 45.0), log)
figure = estimate_figure(estimate, title="momentum observer, K = 45: f̂ per joint")
figure.savefig(work / "estimate.png", dpi=80)
display(Image(filename=str(work / "estimate.png")))

# %% [markdown]
# The log is simulated, so its truth can be read back from the recording (the bag does not
# carry it; the recorder's log does). Away from the instants where something switches on
# or off, the estimate follows the true disturbance closely; right after each switch it
# lags by about 1/K.

# %%
kept = np.isin(driver_log.stamps_ns, log.stamps_ns)  # the samples that survived reading
f_dis = driver_log.f_dis[kept]


def rms(x, axis=None):
    return np.sqrt(np.mean(np.square(x), axis=axis))


calm = np.ones(len(log), bool)
for event in (0.0, 1.5, 2.2, 2.6):
    calm &= ~((log.t >= event) & (log.t < event + 0.3))
error, scale = rms((estimate.f_hat - f_dis)[calm]), rms(f_dis[calm])
print(f"away from the switches: RMS error {error:.3f} N·m against RMS f_dis {scale:.3f} N·m")
assert error < 0.15 * scale

# %% [markdown]
# ## Telling the observer what the model already knows
#
# Most of f̂ before the payload arrives is friction. An identified friction law (here the
# true one, from `friction.json`) given to the observer is taken off the torque, so f̂
# then holds only payload and contact. Before 1.5 s nothing else acts on the arm:

# %%
known = ndo_pin.JointFriction.from_dict(json.load(open(work / "friction.json")))
told = ndo_pin.estimate(ndo_pin.MomentumObserver(model, 45.0, friction=known), log)
early = (log.t > 0.3) & (log.t < 1.5)
before, after = rms(estimate.f_hat[early], axis=0), rms(told.f_hat[early], axis=0)
print("RMS f̂ before 1.5 s [N·m], without / with the friction model:")
for name, b, a in zip(model.names[1:], before, after, strict=True):
    print(f"  {name:13s} {b:6.3f} / {a:6.3f}")
assert np.all(after < 0.3 * before) and before.max() > 1.0

# %% [markdown]
# What is left, 0.2 N·m or less, is what the log itself gets wrong: the driver samples at
# 500 Hz the torque of a 1 kHz controller (the torque logged is not the one held over the
# whole interval), and adds noise and quantisation.
#
# ## The replay
#
# `log_page` writes an offline page (meshcat, no server): the arm moving as logged and f̂
# drawn as the force at the hand that has the same effect on the joints (the push shows
# as a downward arrow from 2.2 s to 2.6 s). Open the file in a browser.

# %%
page = log_page(model, log, told.f_hat, work / "replay.html", title="Panda log: f̂ at the hand")
print(f"{page} ({page.stat().st_size / 1e6:.1f} MB)")
assert page.stat().st_size > 1e6

# %% [markdown]
# The same session from a shell, writing the estimate as CSV and Parquet, the figure and
# the page into a folder:
#
# ```bash
# python -m ndo_pin estimate panda_bag --robot panda_arm --friction friction.json --out out/
# ```
