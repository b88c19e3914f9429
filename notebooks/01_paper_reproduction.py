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
# # Reproducing the paper's simulations
#
# Section 4 of *Nonlinear Disturbance Observer for Robot Manipulators in 3D Space* tests the
# observer on the 3R arm of Table 1 (three 1 m, 2 kg links) under **computed-torque
# control**, with and without the observer, in two cases:
#
# 1. **torque ripple** only (Figs. 2–5);
# 2. **friction in all joints plus an unknown load** (Figs. 6–8),
#
# with the observer gain **c = 50** and friction "adopted from [11]" (Chen et al., 2000:
# Coulomb + viscous). The paper gives no controller gains, trajectory, ripple, friction
# values or payload mass; `ndo_pin.sim.scenarios` fixes them in one readable place, with
# their sources. This notebook runs everything with `ndo_pin.reproduction` (the same code
# as `python -m ndo_pin reproduce`), shows the figures, and says what agrees with the
# paper and what does not.

# %%
import dataclasses
import itertools
import tempfile
from pathlib import Path

import numpy as np
from IPython.display import Image, display

from ndo_pin.reproduction import format_table, reproduce, run_case
from ndo_pin.sim import scenarios
from ndo_pin.sim.ripple import SinusoidalRipple
from ndo_pin.sim.sweep import DEFAULT_PAYLOADS

# %% [markdown]
# ## The two scenarios
#
# Frozen dataclasses: print them to see every value; change one with
# `dataclasses.replace`.

# %%
for scenario in scenarios.SCENARIOS.values():
    print(scenario.title)
    print("  payload :", scenario.payload)
    print("  friction:", scenario.friction)
    print("  ripples :", scenario.ripples)
    print(f"  c = {scenario.gain}, Kp = {scenario.kp} 1/s², Kd = {scenario.kd} 1/s,")
    print(f"  dt = {scenario.dt} s, {scenario.duration} s, metrics after {scenario.transient} s")

# %% [markdown]
# The plant is the nominal model **plus** what the controller does not know: the payload
# is real rigid-body inertia added to a copy of the model, friction and ripple act on the
# joints, and the dynamics are integrated with RK4 sub-steps under a zero-order-hold
# torque. The observer and the controller see only the nominal model.
#
# ## Run both cases and the payload sweep

# %%
out_dir = Path(tempfile.mkdtemp(prefix="ndo-repro-"))
result = reproduce(out_dir, progress=False)
printed = format_table(result.cases, result.sweep)
print(printed)
print(f"\n{len(result.files)} files in {result.elapsed_s:.1f} s")

# %% [markdown]
# The claims below rest on this table: with the NDO the tracking RMSE falls by more than 10×
# on every joint of both cases. The README quotes the table; this cell also checks that the
# README's copy is what the code prints (the runs are seeded: the same on every machine).

# %%
for name, case in result.cases.items():
    assert min(case.improvement) > 10.0, (name, case.improvement)
folders = (Path.cwd(), *Path.cwd().parents)
readme = next(p / "README.md" for p in folders if (p / "README.md").is_file())
main_job = readme.read_text().split("## Main job", 1)[1]
assert printed + "\n" == main_job.split("```text\n", 1)[1].split("```", 1)[0], "README table"

# %% [markdown]
# ## Case 1: torque ripple (the paper's Figs. 2–5)
#
# Fig. 2 — actual (thin solid) and estimated (thick dashed) disturbance:

# %%
display(Image(str(out_dir / "ripple_disturbance.png")))

# %% [markdown]
# Fig. 3 — joint angles, desired (thin solid) and actual (thick dashed), without and with
# the NDO:

# %%
display(Image(str(out_dir / "ripple_joint_angles.png")))

# %% [markdown]
# Fig. 4 — control input without (thin solid) and with (thick dashed) the NDO, and Fig. 5 —
# the tip's path in 3D:

# %%
display(Image(str(out_dir / "ripple_control_input.png")))
display(Image(str(out_dir / "ripple_tip_trajectory.png")))

# %% [markdown]
# ## Case 2: friction and an unknown 2 kg payload (Figs. 6–8)

# %%
for kind in ("disturbance", "joint_angles", "control_input", "tip_trajectory"):
    display(Image(str(out_dir / f"friction_payload_{kind}.png")))

# %% [markdown]
# The tracking error on a log scale makes the gap plain:

# %%
display(Image(str(out_dir / "friction_payload_tracking_error.png")))

# %% [markdown]
# ## A wide range of payloads
#
# The abstract claims superior tracking "with a wide range of payloads". The sweep reruns
# case 2 with payloads from 0 to 5 kg (2.5 times a link's mass):

# %%
display(Image(str(out_dir / "payload_sweep.png")))
ratios = [row.improvement for row in result.sweep]
print("improvement per payload:", ", ".join(f"{r:.0f}x" for r in ratios))
assert [row.payload_kg for row in result.sweep] == list(DEFAULT_PAYLOADS)
assert min(ratios) >= 19.0 and all(b > a for a, b in itertools.pairwise(ratios[1:]))  # 0–5 kg

# %% [markdown]
# Per joint too: every joint tracks more than 5× better with the observer at every payload,
# and the heavier the unknown load, the worse the arm without it does: its error more than
# doubles from 0 to 5 kg.

# %%
per_joint = [
    min(np.divide(row.without.tracking_rmse_rad, row.with_ndo.tracking_rmse_rad))
    for row in result.sweep
]
print("least per-joint improvement per payload:", ", ".join(f"{r:.1f}x" for r in per_joint))
assert min(per_joint) > 5.0, per_joint
growth = result.sweep[-1].rmse_without_rad / result.sweep[0].rmse_without_rad
print(f"error without NDO, 5 kg / 0 kg: {growth:.1f}x")
assert growth > 2.0, growth

# %% [markdown]
# ## Where the observer stops helping: ripple frequency
#
# The estimation error obeys ė = −L e with L = c·X·M⁻¹ (eq. 7). On this arm the slow
# eigenvalues of L at c = 50 are about 9–25 s⁻¹, so the observer passes disturbances below a
# few rad/s and lags faster ones. Repeating case 1 with a single time ripple at rising
# frequency (5 s runs) shows where the 5× improvement ends — and that a larger c moves the
# limit:

# %%
print(f"{'ripple [Hz]':>11} {'c':>5}  improvement per joint")
worst = {}
for c in (50.0, 200.0):
    for frequency in (0.25, 0.5, 1.0, 2.0):
        ripple = SinusoidalRipple((3.0, 5.0, 2.0), (frequency,) * 3, (0.0, 1.0, 2.0))
        case = run_case(dataclasses.replace(scenarios.RIPPLE, ripples=(ripple,), gain=c), 5.0)
        print(f"{frequency:11.2f} {c:5.0f}  " + "  ".join(f"{r:5.1f}x" for r in case.improvement))
        worst[c, frequency] = min(case.improvement)
# At c = 50 the 5× improvement holds up to 0.5 Hz and is lost by 1 Hz; c = 200 keeps it at 1 Hz.
assert worst[50.0, 0.5] > 5.0 > worst[50.0, 1.0] and worst[200.0, 1.0] > 5.0, worst

# %% [markdown]
# ## What agrees with the paper, and what does not
#
# **Agrees**
#
# * The acceleration-free NDO with c = 50 estimates the ripple and the friction-plus-load
#   disturbance closely (Fig. 2 analogue, both cases), from velocities and torques only.
# * With compensation the computed-torque loop tracks far better: in the table above, the
#   per-joint tracking RMSE falls by more than 10× in both cases, and the tip follows the
#   desired 3D curve (Figs. 5, 8) where without the NDO it sags under the unknown load.
# * The improvement holds over the whole payload range swept (0–5 kg), at 19× or more, and
#   from 1 kg on it grows with the payload: a heavier load is a larger, slowly varying
#   disturbance, exactly what the observer assumes (eq. 5).
# * The compensated control input differs from the uncompensated one by roughly the
#   disturbance estimate: more torque where friction and load act (Figs. 4, 7).
#
# **Does not agree, or the paper does not say**
#
# * The paper reports no numbers, so the comparison is qualitative; every value it leaves
#   open (controller gains, trajectory, ripple, friction coefficients, payload) is our
#   choice, listed in `ndo_pin.sim.scenarios`.
# * The benefit is not unconditional: it relies on the disturbance varying slowly against
#   the observer (eq. 5). Ripple above about 0.5 Hz is no longer rejected 5× at c = 50 (the
#   table above); the paper's claim holds for the slow ripple used here, and faster ripple
#   needs a larger c.
# * Where friction reverses sign (a Coulomb jump at each velocity reversal) the estimate
#   lags by about a tenth of a second: the visible steps in case 2's disturbance plot.
# * The estimate starts at zero, so the first fraction of a second is a transient (the
#   metrics skip the first 1 s); the paper does not discuss start-up.
# * The paper's condition (22) on c rests on a diagonal-dominance argument that fails (see
#   `docs/math.md`, section 5); the simulations here do not depend on it.
