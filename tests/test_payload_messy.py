"""Issue 17 item 2: a payload within 5 % on messy, held-out recorded runs (tests/_ur10.py).

The UR10 runs are logged as the issue's UR10e run was (100 Hz with jitter, torque = K·i with
offsets, friction with v_s = 0.05 rad/s, a true robot that is not the URDF, a last wrist
joint the excitation barely moves). Measured here (docs/identification.md, "What
was measured" and §5): the 2.805 kg load from the held-out loaded run with
the identified model, and from loaded minus an unloaded run of the same trajectory started
1.37 s later; the no-payload run reports a mass that is not significant.
"""

from __future__ import annotations

import warnings

import _ur10 as ur
import numpy as np
import pinocchio as pin
import pytest

import ndo_pin
from ndo_pin.identification.filtering import filter_motion
from ndo_pin.logs import configuration
from ndo_pin.residual import PayloadWarning, estimate_payload
from ndo_pin.sim import Payload
from ndo_pin.sim.payload import with_payload

COM = np.array(ur.COM)


@pytest.fixture(scope="module")
def runs():
    return ur.logs()


@pytest.fixture(scope="module")
def identified(runs):
    return ur.identified()


def test_one_log_payload_within_five_percent(runs, identified):
    f_hat = ur.observe(identified.model, runs["loaded"], identified.friction)
    found = estimate_payload(identified.model, runs["loaded"], f_hat, ur.FRAME, delay=1.0 / ur.GAIN)
    error = found.mass / ur.MASS - 1.0
    print(
        f"one log: {found.mass:.3f} ± {found.mass_std:.3f} kg ({100 * error:+.2f} %), COM"
        f" error {100 * np.linalg.norm(found.com - COM):.2f} cm"
    )
    assert abs(error) < 0.05 and found.significant
    assert abs(error) < 0.01  # docs/identification.md's number (−0.04 %), with a margin
    assert np.linalg.norm(found.com - COM) < 0.01
    assert abs(error) < 3.5 * found.mass_std / ur.MASS  # the stated σ covers the error


def test_baseline_aligned_in_time_within_five_percent(runs):
    nominal = ur.nominal()  # no identification: what both runs share cancels
    f_loaded = ur.observe(nominal, runs["loaded"])
    f_unloaded = ur.observe(nominal, runs["unloaded"])
    found = estimate_payload(
        nominal,
        runs["loaded"],
        f_loaded,
        ur.FRAME,
        baseline=(runs["unloaded"], f_unloaded),
        delay=1.0 / ur.GAIN,
    )
    error = found.mass / ur.MASS - 1.0
    print(
        f"baseline: {found.mass:.3f} kg ({100 * error:+.2f} %), lag {found.lag:.4f} s, COM"
        f" error {100 * np.linalg.norm(found.com - COM):.2f} cm"
    )
    # the unloaded run started 1.37 s later on the trajectory: its t − 1.37 s is the loaded t
    np.testing.assert_allclose(found.lag, -ur.SHIFT, atol=5e-3)  # half a 100 Hz period
    assert abs(error) < 0.05 and found.significant
    assert abs(error) < 0.01  # docs/identification.md's number (+0.2 %), with a margin
    # unaligned (the code before the fix), the COM came out 8.7 cm off
    assert np.linalg.norm(found.com - COM) < 0.01


def test_no_payload_is_not_significant_and_warns(runs, identified):
    f_hat = ur.observe(identified.model, runs["unloaded"], identified.friction)
    with pytest.warns(PayloadWarning, match="is not distinguishable from zero"):
        found = estimate_payload(
            identified.model, runs["unloaded"], f_hat, ur.FRAME, delay=1.0 / ur.GAIN
        )
    print(f"no payload: {found.mass:.4f} ± {found.mass_std:.4f} kg")
    assert not found.significant and abs(found.mass) < 3.0 * found.mass_std
    assert abs(found.mass) < 0.02  # docs/identification.md: −0.0096 ± 0.0065 kg


def _exact_residual(log, mass, com, cutoff=10.0):
    """f̂ = −Y π of a load (mass, com) at tool0 on the log's motion, exactly as fitted."""
    model = ur.nominal()
    loaded = with_payload(model, Payload(mass, ur.FRAME, tuple(com)))
    motion = filter_motion(log.t, log.q, log.dq, cutoff=cutoff)
    q = configuration(model, motion.q)
    data, data_l = model.createData(), loaded.createData()
    f = np.array(
        [
            pin.rnea(model, data, q[k], motion.dq[k], motion.ddq[k])
            - pin.rnea(loaded, data_l, q[k], motion.dq[k], motion.ddq[k])
            for k in range(len(q))
        ]
    )
    full = np.zeros_like(log.tau)
    for j in range(model.nv):
        full[:, j] = np.interp(log.t, motion.t, f[:, j])
    return full


def test_a_com_beyond_the_reach_warns(runs):
    log = runs["unloaded"]
    f_hat = _exact_residual(log, 0.5, (0.0, 0.0, 6.0))  # 6 m from the flange
    with pytest.warns(PayloadWarning, match="beyond the robot's reach of \\d.\\d+ m"):
        found = estimate_payload(ur.nominal(), log, f_hat, ur.FRAME, inertia=True)
    np.testing.assert_allclose(found.com[2], 6.0, rtol=0.02)


def test_stated_sigma_covers_the_error_over_seeds(runs):
    """Correlated residuals (an AR(1) of 0.1 s correlation time, as an observer's lagging f̂
    is): over 60 seeds the Newey–West σ covers |m̂ − m| < 2σ at about the normal 95 % rate
    (55/60 measured), where σ̂²(YᵀY)⁻¹ covers far fewer (17/60). With 0.3 s (about 40
    independent samples in the 12 s run) the HAC rate falls to 48/60: a known small-sample
    bias of HAC estimators."""
    log = runs["unloaded"]
    clean = _exact_residual(log, 1.0, ur.COM)
    dt = float(np.median(np.diff(log.t)))
    a = np.exp(-dt / 0.1)
    inside, naive_inside = 0, 0
    for seed in range(60):
        rng = np.random.default_rng(seed)
        white = rng.normal(0, 0.3 * np.sqrt(1 - a**2), clean.shape)
        noise = np.zeros_like(clean)
        for k in range(1, len(noise)):
            noise[k] = a * noise[k - 1] + white[k]
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", PayloadWarning)
            found = estimate_payload(ur.nominal(), log, clean + noise, ur.FRAME, stride=1)
        z = (found.mass - 1.0) / found.mass_std
        inside += abs(z) < 2.0
        naive = found.mass_std * np.sqrt(found.effective_samples / found.samples)
        naive_inside += abs(found.mass - 1.0) < 2.0 * naive
    print(f"covered: HAC {inside}/60, iid {naive_inside}/60")
    assert 51 <= inside <= 60
    assert naive_inside < 30


def test_velocity_scale_chosen_from_the_data(runs, identified):
    """The plant's v_s is 0.05 rad/s: chosen from the data (the default), the moving wrists'
    viscous coefficients come within 10 %; fixed at the old default 0.01 they were ~2×."""
    _, friction = ur.true_ur10()
    report = identified.report
    print(f"v_s chosen: {report.velocity_scale:.4f} rad/s ({report.velocity_scale_source})")
    assert 0.03 < report.velocity_scale < 0.08
    assert "held-out samples" in report.velocity_scale_source
    wrists = [3, 4]  # wrist_1, wrist_2 (wrist_3 barely moves: not excited)
    found = np.asarray(identified.friction.viscous)[wrists]
    np.testing.assert_allclose(found, np.asarray(friction.viscous)[wrists], rtol=0.1)
    fixed = ndo_pin.identify(ur.nominal(), runs["free"], velocity_scale=0.01)
    assert fixed.report.velocity_scale_source == "given"
    assert np.all(np.asarray(fixed.friction.viscous)[wrists] > 1.5 * found)
