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
# # The NDO against the observers people use
#
# The paper says its nonlinear disturbance observer (NDO) can replace a force sensor and
# beats linear disturbance observers (DOBs). Industry estimates external torques with the
# **generalised-momentum observer** (De Luca & Mattone 2005; Orocos KDL's
# `ChainExternalWrenchEstimator`; libfranka's external torque estimate). This notebook
# measures all of them on the same runs and ends with which one to pick when. Every number
# printed below is computed here; the prose says only what the numbers are about.
#
# ## The observers
#
# All estimate f_dis in M(q) q̈ + C q̇ + G = τ + f_dis (eq. 3) from (q, q̇, τ), without
# measuring q̈, and share one interface, `ndo_pin.observers.base.DisturbanceObserver`:
# `update(q, dq, tau, dt)` takes the new sample and the torque held over the interval
# that just ended.
#
# | label | observer | error dynamics |
# |---|---|---|
# | `NDO c·X` | ψ̇ = −L ψ + L (C q̇ + G − τ − p), f̂ = ψ + p, p = c·X·q̇ (eqs. 10–13) | ė = −c·X·M⁻¹ e |
# | `momentum K=45` | r = K (p − p₀ − ∫(τ + Cᵀq̇ − G + r)), p = M q̇ | ė = −K e |
# | `DOB Q¹ ω=45`, `DOB Q² ω=45` | f̂ = Q(s)[M q̈ + C q̇ + G − τ], q̈ = Δq̇/dt, Q = (ω/(s+ω))ⁿ | Q(s) |
# | `DOB decoupled` | the same with M_n = diag(M(q_ref)) and no C, G: the textbook linear DOB | — |
# | `SMO ω=45` | super-twisting on e = p̂ − p, f̂ = σ (docs/observers.md) | ω²/(s + ω)² + switching |
# | `Kalman r=10` | Kalman filter of (p, f) per joint, f a random walk | ω²/(s² + √2ωs + ω²) |
# | `FDO ω=45` | f̂ = ω/(s + ω)[s(M q̇) − Cᵀq̇ + G − τ] by Tustin | ė = −ω e |
#
# The last three (the rest of the family a published UR10e comparison uses: Mamedov & Mikhel,
# *Practical aspects of model-based collision detection*, Front. Robot. AI 7:571574, 2020)
# all filter the same discrete momentum balance f̄ (`ndo_pin.observers.balance`); the
# filtered-dynamics observer is the momentum observer with Tustin's pole in place of the exact
# one, which is why the two print the same numbers below. docs/observers.md has their
# equations, bounds and the choice between them.
#
# The momentum observer is the NDO with p(q, q̇) = K M(q) q̇ (when the Ṁ term is kept;
# `tests/test_momentum_observer.py`), and DOB Q¹ on the rigid-body model is the NDO's
# discrete step with L = ω·I. Velocity noise enters them differently: p = c·X·q̇ and
# p = K M q̇ pass it straight into f̂; Q¹ passes ω·M·Δq̇ of it; Q² rolls it off.

# %%
import tempfile
from pathlib import Path

import numpy as np
import pinocchio as pin
from IPython.display import Image, Markdown, display

from ndo_pin.comparison import scenarios
from ndo_pin.comparison.arms import panda_arm
from ndo_pin.comparison.figure import save_comparison_figure
from ndo_pin.comparison.findings import findings, recommendation, tracking_claim
from ndo_pin.comparison.kdl import TORQUE_TOLERANCE, WRENCH_TOLERANCE, run_kdl_protocol
from ndo_pin.comparison.recorded import moving_arm_errors
from ndo_pin.comparison.study import STEP_WRENCHES, observers_for, run_comparison, table
from ndo_pin.comparison.touches import read_touch_trial, touch_comparison
from ndo_pin.comparison.tracking import NONE, closed_loop_tracking
from ndo_pin.observers.base import DisturbanceObserver
from ndo_pin.observers.momentum import MomentumObserver
from ndo_pin.observers.nonlinear import NonlinearDisturbanceObserver
from ndo_pin.wrench import estimate_wrench

panda = panda_arm()
for label, make in observers_for(panda.name, decoupled=True).items():
    observer = make(panda.model)
    print(f"{label:14s} {type(observer).__name__:28s}", isinstance(observer, DisturbanceObserver))

# %% [markdown]
# ## The runs
#
# `run_comparison` (in `ndo_pin.comparison.study`) runs, with the controller ignoring the
# estimates so that every observer reads the same samples:
#
# * the paper's two cases on its 3R arm (torque ripple; friction and an unknown 2 kg payload), 10 s,
#   RMS error after 1 s, at the paper's c = 50 and at K = ω = 45 (KDL's gain), plus the NDO
#   at c = 250, which settles as fast as K = 45 after a step on this arm;
# * a step wrench at the tip while the arm holds a pose, on the 3R arm and on the 7-DOF
#   Franka Panda (example-robot-data, fingers locked): 5 % settling time, and the σ that
#   white noise of 0.01 rad/s on the measured q̇ adds to f̂;
# * the same step for a sweep of gains per family (settling time against noise);
# * the cost of one `update`, timed like `python -m ndo_pin bench` (best batch), next to
#   one Pinocchio ABA call on the same model.

# %%
result = run_comparison()
print(table(result))

# %%
out_dir = Path(tempfile.mkdtemp(prefix="ndo-compare-"))
display(Image(str(save_comparison_figure(out_dir, result))))

# %% [markdown]
# (a) The error after the step on the Panda: momentum and DOB Q¹ lie on one curve. (b) Every
# gain of each family: faster settling costs noise, and the families sit on parallel lines;
# lower is better at equal settling time. (c) The paper's cases. (d) Cost; the dotted line is
# one ABA call.
#
# ## Speed against noise, at equal settling time
#
# The published gains do not settle equally fast, so comparing them at those gains mixes
# the observer with its tuning. The sweep allows the fair comparison: the noise of each
# family interpolated (log–log) at the settling time of the NDO at its gain.

# %%
found = findings(result)
for arm in result.settling:
    print(
        f"{arm}: NDO settles in {found.ndo_settling[arm]:.3f} s; at that speed it passes"
        f" {found.noise_vs_momentum[arm]:.1f}× the momentum observer's noise and"
        f" {found.noise_vs_dob2[arm]:.1f}× DOB Q²'s"
    )
for case in result.paper_rms:
    print(
        f"{case}: RMS error NDO c=50 / momentum = {found.ndo_vs_momentum[case]:.2f},"
        f" NDO c=250 (speed-matched) / momentum = {found.matched_vs_momentum[case]:.2f},"
        f" decoupled DOB / NDO c=50 = {found.decoupled_vs_ndo[case]:.0f}"
    )

# %% [markdown]
# The claims below rest on these numbers (seeded runs: they are the same on every machine).

# %%
for arm in result.settling:
    assert 15.0 < found.noise_vs_dob2[arm] < 21.0, found.noise_vs_dob2  # "16–20×"
    assert 1.8 < found.noise_vs_momentum[arm] < 2.8, found.noise_vs_momentum  # "1.9–2.7×"
for case in result.paper_rms:
    assert 1.7 < 1.0 / found.matched_vs_momentum[case] < 2.2  # NDO c=250: "1.8–2.1× lower"
    assert found.decoupled_vs_ndo[case] > 10.0  # the decoupled DOB's estimate holds G
assert found.momentum_dob1_gap < 0.005  # momentum K=45 and DOB Q¹ ω=45: "within 0.5 %"

# %% [markdown]
# The docs' comparison table (docs/comparison.md) quotes the settling times and noise above (its
# cost row is one run of the timing harness); this cell checks its copy against these numbers.

# %%
labels = ("NDO c·X", "momentum K=45", "DOB Q¹ ω=45", "DOB Q² ω=45")
arms = ("arm3r", "panda (7 DOF)")
rows = {
    "5 % settling after a step wrench [s]": result.settling,
    "σ(f̂) from velocity noise [N·m]": result.noise,
}
folders = (Path.cwd(), *Path.cwd().parents)
pages = (p / "docs" / "comparison.md" for p in folders)
readme = next(page for page in pages if page.is_file()).read_text()
for title, measured in rows.items():
    cells = [" / ".join(f"{measured[arm][label]:.3f}" for arm in arms) for label in labels]
    row = f"| {title} | " + " | ".join(cells) + " |"
    print(row)
    assert row in readme, "the comparison table of docs/comparison.md differs from this run"

# %% [markdown]
# ## The paper's claim, in closed loop
#
# The paper's claim against linear DOBs is about control, and the decoupled DOB's estimation
# error cannot test it: its output holds gravity, Coriolis and coupling by construction, so
# its error against f_dis mostly measures G. Here each observer in turn closes the loop of
# both cases (computed torque on the nominal model, τ = CTC − f̂; `closed_loop_tracking`,
# 10 s, tracking RMSE after 1 s, norm over the joints):

# %%
tracking = closed_loop_tracking(10.0)
print(tracking.table())
display(Markdown(tracking_claim(tracking)))
# The decoupled DOB is worse than no compensation in both cases, and far worse than the NDO;
# on the rigid-body model, DOB Q¹ tracks better than the NDO at c = 50 and DOB Q² worse.
assert all(r > 1.0 for r in tracking.ratio("DOB decoupled", NONE).values())
assert all(r > 20.0 for r in tracking.ratio("DOB decoupled", "NDO c·X").values())
assert all(r > 1.3 for r in tracking.ratio("NDO c·X", "DOB Q¹ ω=45").values())
assert all(r < 0.9 for r in tracking.ratio("NDO c·X", "DOB Q² ω=45").values())

# %% [markdown]
# ## KDL's estimator test protocol on the 7-DOF arm
#
# The protocol of KDL's `ExternalWrenchEstimatorTest` (`ndo_pin.comparison.kdl` lists how
# this version differs): 1 kHz, a Cartesian PD controller, a random tip wrench switched on at
# 0.2 s, checked at 0.4 s — every wrench component within 0.5 and every joint torque within
# 0.3 N·m. Three seeds of three cases each; the NDO at c = 50 shows that the check can fail.

# %%
kdl_observers = {
    "momentum K=45": lambda model: MomentumObserver(model, 45.0),
    "NDO c=100": lambda model: NonlinearDisturbanceObserver(model, 100.0),
    "NDO c=50": lambda model: NonlinearDisturbanceObserver(model, 50.0),
}
outcomes = [o for seed in (0, 1, 2) for o in run_kdl_protocol(panda, kdl_observers, seed=seed)]
print(f"tolerances: wrench {WRENCH_TOLERANCE}, torque {TORQUE_TOLERANCE} N·m")
for name in kdl_observers:
    mine = [o for o in outcomes if o.observer == name]
    wrench = max(np.abs(o.wrench_error).max() for o in mine)
    torque = max(np.abs(o.torque_error).max() for o in mine)
    passed = sum(o.passed for o in mine)
    print(
        f"{name:14s} passed {passed}/{len(mine)}, max |wrench error| {wrench:.3f},"
        f" max |torque error| {torque:.3f} N·m"
    )
passes = {name: sum(o.passed for o in outcomes if o.observer == name) for name in kdl_observers}
assert passes == {"momentum K=45": 9, "NDO c=100": 9, "NDO c=50": 7}, passes

# %% [markdown]
# The three momentum-balance observers at their defaults on the same protocol:

# %%
family = {
    k: v for k, v in observers_for(panda.name).items() if k.split()[0] in ("SMO", "Kalman", "FDO")
}
outcomes = [o for seed in (0, 1, 2) for o in run_kdl_protocol(panda, family, seed=seed)]
for name in family:
    mine = [o for o in outcomes if o.observer == name]
    torque = max(np.abs(o.torque_error).max() for o in mine)
    print(f"{name:14s} passed {sum(o.passed for o in mine)}/9, max |torque error| {torque:.3f} N·m")
    assert sum(o.passed for o in mine) == 9, name

# %% [markdown]
# ## The family on a real Panda's touches, and on a moving arm as a driver logs it
#
# Real data: five trials of a person touching one link of a Panda that holds a pose
# (tests/data/panda_touches: 100 Hz of new states, link-side torque sensors). Each observer
# runs over each trial on the nominal model; `detect_contacts` with its defaults, k raised
# from 6 until no event lies away from every touch (`ndo_pin.comparison.touches`): touches
# found and the delay after the glove's mark at that same false-alarm count (zero), and the
# residual's RMS where nothing touches the arm. There is no real free-motion Panda log in
# this repository, so the moving-arm numbers come from the simulator through the messy
# recorder (1 kHz with jitter, velocity noise 2e-3 rad/s, encoder quantum, torque noise,
# repeated messages; `ndo_pin.comparison.recorded`), labelled as simulated.

# %%
data_dir = next(p / "tests" / "data" / "panda_touches" for p in folders
                if (p / "tests" / "data" / "panda_touches").is_dir())  # fmt: skip
trials = [read_touch_trial(path) for path in sorted(data_dir.glob("*.csv.gz"))]
six = observers_for(panda.name)
touches = touch_comparison(six, trials, panda.model)
moving = moving_arm_errors(panda, six)
print("observer        | found | k   | delay median / max [s] | quiet RMS | moving RMS (sim) [N·m]")
for label, score in touches.items():
    print(
        f"{label:15s} | {score.found}/{score.total} | {score.k:4.1f} |"
        f" {score.delay_median:.3f} / {score.delay_max:.3f} |"
        f" {np.linalg.norm(score.quiet_rms):.3f} | {np.linalg.norm(moving[label]):.3f}"
    )
# On the real touches, every momentum-balance observer at its default finds all 77 at the
# detector's own k = 6 except the sliding-mode one, whose switching chatters at 100 Hz
# (S₁·dt = 0.11 N·m a step) and needs k = 8.49 to stay free of false alarms, where it finds
# 76 at 2.7× the momentum observer's median delay; the NDO misses 8.
for label in ("momentum K=45", "DOB Q¹ ω=45", "DOB Q² ω=45", "Kalman r=10", "FDO ω=45"):
    assert touches[label].found == 77 and touches[label].k == 6.0, label
assert touches["SMO ω=45"].found == 76 and touches["SMO ω=45"].k == 8.49
ratio = touches["SMO ω=45"].delay_median / touches["momentum K=45"].delay_median
assert 2.6 < ratio < 2.8, ratio
assert touches["NDO c·X"].found == 69
assert all(s.false_alarms == 0 for s in touches.values())
quiet = {label: np.linalg.norm(s.quiet_rms) for label, s in touches.items()}
assert 4.0 < quiet["SMO ω=45"] / quiet["momentum K=45"] < 5.0  # measured 4.5×
assert quiet["Kalman r=10"] < quiet["momentum K=45"]  # 0.158 against 0.178 N·m
# On the simulated moving arm, the Kalman filter's error is the lowest, 2.6× below the
# momentum observer's; the FDO equals the momentum observer to 0.3 %.
moving_norm = {label: np.linalg.norm(v) for label, v in moving.items()}
assert min(moving_norm, key=moving_norm.get) == "Kalman r=10"
assert 2.3 < moving_norm["momentum K=45"] / moving_norm["Kalman r=10"] < 2.9
np.testing.assert_allclose(moving_norm["FDO ω=45"], moving_norm["momentum K=45"], rtol=3e-3)

# %% [markdown]
# ## From joint torques to a tip wrench
#
# `ndo_pin.wrench.estimate_wrench(model, q, tau_ext, frame)` solves J_f(q)ᵀ w = τ_ext with
# a truncated SVD pseudo-inverse of the frame Jacobian (world-aligned axes at the frame's
# origin). With 7 joints and a well-conditioned Jacobian all six components are observable;
# near a singularity the result reports a lower `rank` and the wrench directions no joint
# torque reveals (`unobservable`) instead of returning zeros for them as if they were known.
#
# The step wrench on the Panda, with and without velocity noise, read through both
# observers' output:

# %%
wrench_true = np.array(STEP_WRENCHES[panda.name])
pair = {
    "NDO c=100": lambda model: NonlinearDisturbanceObserver(model, 100.0),
    "momentum K=45": lambda model: MomentumObserver(model, 45.0),
}
data = panda.model.createData()
frame = panda.model.getFrameId(panda.frame)
force_sigma = {}
for noise in (0.0, 0.01):
    run = scenarios.step_wrench(panda, wrench_true, pair, 0.1, 0.8, velocity_noise=noise)
    late = run.time >= 0.5
    for label, estimates in run.estimates.items():
        errors = np.array(
            [
                estimate_wrench(panda.model, q, f, frame, data=data).wrench - wrench_true
                for q, f in zip(run.q[late], estimates[late], strict=True)
            ]
        )
        rms = np.sqrt(np.mean(errors**2, axis=0))
        force_sigma[noise, label] = np.linalg.norm(rms[:3])
        print(
            f"σ(q̇) = {noise:4} rad/s, {label:14s} from 0.5 s: RMS force error"
            f" {np.linalg.norm(rms[:3]):.2e} N, moment error {np.linalg.norm(rms[3:]):.2e} N·m"
        )
ratio = force_sigma[0.01, "NDO c=100"] / force_sigma[0.01, "momentum K=45"]
print(f"with noise, the NDO's force error is {ratio:.1f}× the momentum observer's")
assert 3.5 < ratio < 4.3, ratio  # "3.9× noisier"
last = estimate_wrench(panda.model, run.q[-1], run.estimates["momentum K=45"][-1], frame)
print("rank", last.rank, "σ(Jᵀ)", np.round(last.singular_values, 3))

# %% [markdown]
# Noise-free, both recover the wrench. With velocity noise the wrench carries the noise of
# f̂, magnified where the Jacobian's singular values are small: the wrist joints, whose
# torques decide the moment and much of the force, are exactly where c·X·q̇ puts the most
# noise (row i of X sums i velocities). At the arm's neutral pose, stretched straight up,
# one singular value is zero:

# %%
q_up = pin.neutral(panda.model)
jacobian = pin.computeFrameJacobian(panda.model, data, q_up, frame, pin.LOCAL_WORLD_ALIGNED)
upright = estimate_wrench(panda.model, q_up, jacobian.T @ wrench_true, frame)
print("neutral pose: rank", upright.rank, "of 6; σ(Jᵀ) =", np.round(upright.singular_values, 4))
print("unobservable direction:", np.round(upright.unobservable[:, 0], 3))
print("true wrench          :", wrench_true)
print("estimated wrench     :", np.round(upright.wrench, 3))
error = upright.wrench - wrench_true
along = upright.unobservable @ (upright.unobservable.T @ error)
print(f"error along it: {np.linalg.norm(along):.3f}, elsewhere {np.linalg.norm(error - along):.0e}")

# %% [markdown]
# ## Which observer to pick when
#
# Written by `ndo_pin.comparison.findings.recommendation` from the numbers above:

# %%
display(Markdown(recommendation(found, tracking)))
