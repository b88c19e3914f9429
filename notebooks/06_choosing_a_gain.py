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
# # Choosing the gain: from "is c = 50 stable?" to "the best gain for my arm and my encoder"
#
# The paper picks p(q̇) = c·X·q̇ with c = 50. Three questions follow, and the package answers
# each with one call:
#
# 1. **Is it stable, and how fast does the error decay?** `ndo_pin.certify`.
# 2. **How fast does it settle after a step, and how much velocity noise does it pass?**
#    `ndo_pin.bandwidth`, and a simulated step with noise.
# 3. **Which gain should I use?** `ndo_pin.design_gain`: the fastest certified gain for a
#    noise budget, or the quietest for a required rate.
#
# The error e = f_dis − f̂ of the NDO obeys ė = −Y M(q)⁻¹ e. With z = Y⁻¹e and
# V = zᵀ M(q) z, V̇ = −zᵀ(Y + Yᵀ − Ṁ)z, so wherever Y + Yᵀ − Ṁ ⪰ 2β M the norm
# ‖z‖_M = √V decays at least like e^(−βt). The certificate searches the worst configuration
# and velocity for both the stability threshold and β. Every number below is computed here
# and asserted.

# %%
import tempfile
from pathlib import Path

import numpy as np
from IPython.display import Image, display

import ndo_pin
from ndo_pin.comparison import arms, metrics, scenarios
from ndo_pin.comparison.frontier import frontier_figure, gain_comparison, gain_frontier
from ndo_pin.comparison.study import STEP_WRENCHES

arm = arms.arm3r()
model = arm.model
X = np.tril(np.ones((3, 3)))

# %% [markdown]
# ## 1. Is c = 50 stable on the bundled arm for |q̇ᵢ| ≤ 1 rad/s?

# %%
cert = ndo_pin.certify(model, gain=50.0, dq_max=1.0)
print(f"certified threshold c_min = {cert.c_min:.2f} (largest value found {cert.c_found:.2f})")
print(f"c = 50 stable: {cert.stable}; error decays at least like e^(-{cert.decay_rate:.2f} t)")
print(f"slowest decay at q = {np.round(cert.rate_q, 2)} rad, q̇ = {cert.rate_dq} rad/s")
assert cert.stable and abs(cert.c_min - 5.56) < 0.02
assert abs(cert.decay_rate - 4.28) < 0.02

# %% [markdown]
# So c = 50 is nine times the threshold, yet the decay rate is only about 4.3 1/s: the
# shape X, not the scale, holds it back.
#
# ## 2. Settling and noise
#
# At a frozen pose the observer's poles are the eigenvalues of Y M(q)⁻¹; the slowest one
# sets the settling time (5 % at ln(20)/λ for one mode). `bandwidth` gives the range a step
# response can take, widened by how far Y M⁻¹ is from a normal matrix (κ = cond of its
# eigenvectors). A step wrench at the tip, simulated with the plant, measures it.

# %%
wrench = np.array(STEP_WRENCHES[arm.name])
paper = {"50·X": lambda m: ndo_pin.NonlinearDisturbanceObserver(m, gain=50.0)}
run = scenarios.step_wrench(arm, wrench, paper, 0.1, 0.8)
band = ndo_pin.bandwidth(model, 50.0, run.q)
measured = metrics.settling_time(run, "50·X")
low, high = band.settling_range
print(f"poles {band.slowest:.1f} … {band.fastest:.1f} 1/s, κ = {band.eigenvector_condition:.1f}")
print(f"predicted 5 % settling {low:.3f} … {high:.3f} s; measured {measured:.3f} s")
assert low <= measured <= high and abs(measured - 0.313) < 0.01

# %% [markdown]
# White noise of σ on the measured velocity reaches f̂ straight through p = Y q̇: its RMS is
# ‖Y Σ‖_F with Σ = diag(σ), ‖Y‖_F σ for equal σ per joint. For an encoder-derived velocity
# with σ = 0.01 rad/s, 50·X passes ‖50·X‖_F·0.01 = 1.22 N·m RMS (summed over the joints).

# %%
sigma = 0.01  # [rad/s]
budget = float(np.linalg.norm(50.0 * X))
print(f"‖50·X‖_F = {budget:.1f} N·m·s/rad → {budget * sigma:.2f} N·m RMS in f̂")
assert abs(budget * sigma - 1.22) < 0.01

# %% [markdown]
# ## 3. The best gain at the same noise
#
# `design_gain` solves a semidefinite program: maximize β subject to
# Y + Yᵀ − Ṁ(q, q̇) ⪰ 2β M(q) at sampled configurations and every velocity vertex, with
# ‖Y Σ‖_F at most the budget. Sampled constraints are no proof, so `certify` then checks
# the design with its own search and margin, and the SDP is solved again with whatever slower
# configurations it found until the two agree. The rate reported is `certify`'s.

# %%
design = ndo_pin.design_gain(model, 1.0, noise=budget * sigma, velocity_noise=sigma)
print(np.round(design.gain, 1))
print(
    f"certified rate {design.decay_rate:.1f} 1/s (50·X: {cert.decay_rate:.2f}) at the same"
    f" noise {design.noise:.2f} N·m; {design.status}, SDP {design.solve_time:.2f} s"
)
assert abs(design.noise - 1.22) < 0.01 and design.decay_rate > 3.0 * cert.decay_rate
assert abs(design.decay_rate / cert.decay_rate - 3.4) < 0.1

# %% [markdown]
# A 3.4× faster certified observer for the same noise. Read the other way, for a required
# rate, `design_gain(..., rate=...)` finds the quietest gain: here for 10 1/s, against the
# c·X that reaches the same certified rate.

# %%
quiet = ndo_pin.design_gain(model, 1.0, rate=10.0, velocity_noise=sigma)
scaled = ndo_pin.design_gain(model, 1.0, rate=10.0, velocity_noise=sigma, shape="paper")
c = scaled.gain[0, 0]
print(f"rate 10 1/s: designed Y passes {quiet.noise:.2f} N·m, {c:.0f}·X passes {scaled.noise:.2f}")
assert quiet.decay_rate >= 10.0 and scaled.decay_rate >= 10.0
assert scaled.noise > 3.0 * quiet.noise

# %% [markdown]
# ## Where the paper's rule of thumb sits
#
# The frontier (certified rate against noise) of the designed symmetric Y and of c·X, with
# four observers measured on the step-wrench run with σ = 0.01 rad/s: the paper's 50·X, the
# designed Y at the same ‖Y‖_F, c·X scaled up to the designed rate, and the momentum observer
# tuned to settle as fast as the designed Y.

# %%
points = gain_frontier(arm)
rows = gain_comparison(arm)
for row in rows:
    print(
        f"{row.label:28s} rate {row.decay_rate:5.1f} 1/s  σ(f̂) {row.noise:.2f} N·m"
        f"  settling {row.settling:.3f} s"
    )
by = {row.label.split(" ")[0]: row for row in rows}
assert by["designed"].settling < 0.6 * by["paper"].settling
assert abs(by["designed"].noise / by["paper"].noise - 1.0) < 0.1
assert abs(by["momentum,"].noise / by["designed"].noise - 1.0) < 0.1
assert abs(by["designed"].settling - 0.17) < 0.01 and abs(by["paper"].settling - 0.31) < 0.01
matched = next(row for row in rows if "designed Y's rate" in row.label)
assert 2.5 < matched.noise / by["designed"].noise < 3.5
folder = Path(tempfile.mkdtemp())
frontier_figure({arm.name: points}, {arm.name: rows}).savefig(folder / "frontier.png", dpi=90)
display(Image(folder / "frontier.png"))

# %% [markdown]
# At equal noise the designed gain settles about twice as fast as 50·X (0.17 s against
# 0.31 s), and it passes the same velocity noise as the momentum observer tuned to the same
# settling time, where c·X passes about three times as much. The paper's rule of thumb costs
# speed, not stability.
#
# ## For my arm and my encoder
#
# The same call with your model, velocity box and per-joint noise: σ in rad/s for revolute
# joints and m/s for prismatic ones (the noise figure is then in each joint's effort unit).
# On the 7-DOF Panda (fingers locked), with |q̇ᵢ| ≤ 1 rad/s:

# %%
panda = arms.panda_arm().model
panda_paper = ndo_pin.certify(panda, gain=50.0, dq_max=1.0)
panda_budget = float(np.linalg.norm(50.0 * np.tril(np.ones((7, 7)))))
panda_design = ndo_pin.design_gain(panda, 1.0, noise=panda_budget, n_samples=32, n_certify=256)
print(
    f"Panda: 50·X certified at {panda_paper.decay_rate:.1f} 1/s; the designed Y at the same"
    f" ‖Y‖_F = {panda_budget:.0f} at {panda_design.decay_rate:.1f} 1/s"
)
assert panda_design.decay_rate > 4.0 * panda_paper.decay_rate
