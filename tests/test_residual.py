"""Payload and contacts from the residual, on seeded logs of the true Panda (tests/_robots.py).

Measured here (docs/identification.md quotes it): payloads of 0.5 and 5 kg within 3 % in mass
and 1 cm in COM at 1 kHz, from one loaded log with an identified model and from loaded minus
unloaded runs; no false alarm over 60 s of quiet motion; pushes on each of the 7 links
detected within 20 ms and isolated to their link.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
from _logs import observe, push, record
from _robots import panda

import ndo_pin
from ndo_pin.residual import PoorExcitationWarning, detect_contacts, estimate_payload
from ndo_pin.residual.thresholds import SMOOTH
from ndo_pin.sim import Payload

GAIN = 100.0  # momentum observer gain [1/s]: f̂ lags f_dis by about 1/GAIN
FRAME = "panda_hand_tcp"
COM = np.array([0.02, -0.01, 0.06])  # [m] in the TCP frame


def _payload(mass, attach_time=0.0):
    moment = mass * 0.1**2 / 6.0  # a 10 cm cube
    return Payload(mass, FRAME, tuple(COM), (moment,) * 3, attach_time=attach_time)


@pytest.mark.parametrize("mass", [0.5, 5.0])
def test_payload_from_one_log_with_the_identified_model(truth, identified, mass):
    true, friction = truth
    log = record(true, friction, 17.0, seed=11, payload=_payload(mass, attach_time=2.0))
    f_hat = observe(identified.model, log, identified.friction, GAIN)
    found = estimate_payload(identified.model, log, f_hat, FRAME, start=2.5, delay=1.0 / GAIN)
    print(
        f"{mass} kg: mass error {100 * (found.mass / mass - 1):.2f} %, COM error"
        f" {100 * np.linalg.norm(found.com - COM):.2f} cm, ±{found.mass_std:.4f} kg"
    )
    assert abs(found.mass / mass - 1.0) < 0.03
    assert np.linalg.norm(found.com - COM) < 0.01
    # the table of docs/identification.md (−0.02 % / −0.10 %, 4.0 / 1.0 mm), with a margin
    assert abs(found.mass / mass - 1.0) < 0.005 and np.linalg.norm(found.com - COM) < 0.005
    assert found.samples > 2000 and found.unexcited == ()
    assert 0 < found.mass_std < 0.03 * mass


@pytest.mark.parametrize("mass", [0.5, 5.0])
def test_payload_from_loaded_minus_unloaded_runs(truth, mass):
    true, friction = truth
    nominal = panda()  # no identification: what both runs share cancels
    loaded = record(true, friction, 15.0, seed=12, payload=_payload(mass))
    unloaded = record(true, friction, 15.0, seed=12)
    f_loaded, f_unloaded = (
        observe(nominal, loaded, None, GAIN),
        observe(nominal, unloaded, None, GAIN),
    )
    found = estimate_payload(
        nominal, loaded, f_loaded, FRAME, baseline=(unloaded, f_unloaded), delay=1.0 / GAIN
    )
    print(
        f"{mass} kg (difference): mass error {100 * (found.mass / mass - 1):.2f} %,"
        f" COM error {100 * np.linalg.norm(found.com - COM):.2f} cm"
    )
    assert abs(found.mass / mass - 1.0) < 0.03
    assert np.linalg.norm(found.com - COM) < 0.01
    # the table of docs/identification.md (−0.18 % / −0.18 %, 2.4 / 1.7 mm), with a margin
    assert abs(found.mass / mass - 1.0) < 0.005 and np.linalg.norm(found.com - COM) < 0.005


def test_payload_with_inertia_on_exact_residuals():
    model = panda()
    payload = Payload(2.0, FRAME, (0.01, -0.02, 0.05), (0.01, 0.012, 0.008))
    log = record(model, None, 10.0, seed=3, payload=payload, dq_noise=0.0, tau_noise=0.0)
    found = estimate_payload(model, log, log.f_dis, FRAME, inertia=True)  # f_dis: exact
    np.testing.assert_allclose(found.mass, 2.0, rtol=2e-3)
    np.testing.assert_allclose(found.com, payload.com, atol=5e-4)
    np.testing.assert_allclose(found.inertia, np.diag(payload.inertia), atol=1e-3)


def test_payload_warns_when_the_poses_do_not_excite():
    model = panda()
    log = record(model, None, 2.0, seed=3)
    still = ndo_pin.JointLog.from_arrays(
        log.t,
        np.tile(log.q[0], (len(log.t), 1)),
        log.tau,
        dq=np.zeros_like(log.dq),
        joint_names=log.joint_names,
    )
    with pytest.warns(PoorExcitationWarning, match="do not excite the payload's .*mc"):
        found = estimate_payload(model, still, np.zeros_like(log.tau), FRAME)
    assert found.unexcited and np.isinf(found.standard_errors).any()


def test_payload_refuses_bad_inputs(truth):
    model = panda()
    log = record(model, truth[1], 1.0, seed=3)
    with pytest.raises(
        ndo_pin.InvalidInputError, match="expected frame as the name of a frame of the model, got"
    ):
        estimate_payload(model, log, np.zeros_like(log.tau), "nope")
    with pytest.raises(ndo_pin.InvalidInputError, match=r"expected f_hat .* \(\d+, 7\)"):
        estimate_payload(model, log, np.zeros((5, 7)), FRAME)


@pytest.fixture(scope="module")
def pushed(truth, identified):
    """21 s: 5 s quiet, then one 0.3 s push of 60 N on each link 1..7, 2 s apart."""
    true, friction = truth
    starts = {link: 6.0 + 2.0 * (link - 1) for link in range(1, 8)}
    pushes = [push(link, start, seed=5) for link, start in starts.items()]
    log = record(true, friction, 21.0, seed=5, contacts=pushes)
    return log, observe(identified.model, log, identified.friction, GAIN), starts


def test_pushes_detected_within_20_ms_and_isolated_to_their_link(pushed, identified):
    log, estimate, starts = pushed
    events = detect_contacts(
        estimate, quiet=(0.5, 5.5), model=identified.model, log=log, frame="panda_link7"
    )
    assert len(events) == 7
    thresholds = ndo_pin.residual.contact_thresholds(estimate, (0.5, 5.5))
    for (link, start), event in zip(starts.items(), events, strict=True):
        during = (log.t >= start + 0.05) & (log.t < start + 0.3)
        # the stated condition: the push's own joint torque exceeds twice its threshold
        assert np.abs(log.f_ext[during, link - 1]).min() > 2 * thresholds[link - 1]
        delay = event.start - start
        print(f"link {link}: delay {1e3 * delay:.0f} ms, isolated to {event.joint_name}")
        assert 0.0 <= delay <= 0.020
        assert event.joint_name == f"panda_joint{link}"
        assert event.wrench is not None and event.wrench.rank == 6


def test_no_false_alarm_over_60_s_of_quiet_motion(truth, identified):
    true, friction = truth
    log = record(true, friction, 65.0, seed=6)
    estimate = observe(identified.model, log, identified.friction, GAIN)
    events = detect_contacts(estimate, quiet=(0.5, 5.0))
    late = [e for e in events if e.start > 5.0]
    thresholds = ndo_pin.residual.contact_thresholds(estimate, (0.5, 5.0))
    # what the detector compares: f̂ through its one-sample first-order filter
    x, a = estimate.f_hat.copy(), 1.0 - np.exp(-1.0 / SMOOTH)
    for k in range(1, len(x)):
        x[k] = x[k - 1] + a * (estimate.f_hat[k] - x[k - 1])
    worst = np.max(np.abs(x[log.t > 5.0]) / thresholds)
    print(f"60 s quiet: {len(late)} events, largest |f̂|/T = {worst:.2f}")
    assert late == []
    assert worst < 1.0  # the page's 0.86: not even a sample too short to count as an event


def test_detect_contacts_on_a_synthetic_residual():
    t = np.arange(3000) * 1e-3
    f_hat = np.zeros((3000, 3))
    f_hat[1000:1200, :2] = [2.0, -3.0]  # touches joints 1-2: the link of joint 2 or beyond
    f_hat[2000:2002, 0] = 5.0  # 2 ms: shorter than min_duration
    events = detect_contacts(SimpleNamespace(t=t, f_hat=f_hat), threshold=1.0)
    assert len(events) == 1
    event = events[0]
    # a given threshold alone: f̂ as it is (no filter), the event's last sample is the push's
    assert (event.start, event.end, event.joint, event.joint_name) == (1.0, 1.199, 1, "joint_2")
    # filtered (one sample), joint 2 is still −3/e after the drop, above h·T = 0.5: 1 ms more
    (filtered,) = detect_contacts(SimpleNamespace(t=t, f_hat=f_hat), threshold=1.0, smooth=1.0)
    assert (filtered.start, filtered.end, filtered.joint) == (1.0, 1.2, 1)
    np.testing.assert_allclose(event.peak, [2.0, -3.0, 0.0])
    # tared on a quiet first 0.9 s: the same event (the floor 0.3 N·m under a zero spread)
    (tared,) = detect_contacts(SimpleNamespace(t=t, f_hat=f_hat), quiet=(0.0, 0.9))
    assert (tared.start, tared.end, tared.joint) == (1.0, 1.201, 1)  # h·T = 0.2: 3/e² above


def test_contact_thresholds_need_a_real_quiet_segment():
    t = np.arange(100) * 1e-3
    estimate = SimpleNamespace(t=t, f_hat=np.zeros((100, 2)))
    with pytest.raises(ndo_pin.InvalidInputError, match="at least 10 samples in the quiet"):
        detect_contacts(estimate, quiet=(5.0, 6.0))
    with pytest.raises(
        ndo_pin.InvalidInputError,
        match=r"threshold as a positive finite scalar or shape \(2,\), got \[-1.0",
    ):
        detect_contacts(estimate, threshold=[-1.0, 1.0])
    with pytest.raises(ndo_pin.InvalidInputError, match="model, log and frame together"):
        detect_contacts(estimate, threshold=1.0, frame="tip")


def test_pushes_detected_within_the_readme_delay(pushed):
    """docs/identification.md: the seven 60 N pushes are detected 1–5 ms after their onset
    (margin: 8 ms)."""
    _, estimate, starts = pushed
    events = detect_contacts(estimate, quiet=(0.5, 5.5))
    delays = np.array([e.start for e in events]) - np.array(list(starts.values()))
    assert 0.0 < delays.min() and delays.max() <= 0.008


def test_contacts_figure_draws_each_joint_its_thresholds_and_the_events():
    from matplotlib.colors import to_rgb

    from ndo_pin.residual import contact_thresholds
    from ndo_pin.residual.figure import contacts_figure

    t = np.arange(2000) * 1e-3
    f_hat = np.zeros((2000, 3))
    f_hat[1000:1200, :2] = (2.0, -3.0)
    estimate = SimpleNamespace(t=t, f_hat=f_hat, joint_names=("a", "b", "c"))
    events = detect_contacts(estimate, threshold=1.0, smooth=None)
    thresholds = np.array([1.0, 1.5, 2.0])
    fig = contacts_figure(estimate, events, thresholds)
    axes = fig.axes
    assert [ax.get_ylabel() for ax in axes] == ["a\n[N·m]", "b\n[N·m]", "c\n[N·m]"]
    assert fig._suptitle.get_text().startswith("1 contact event(s)")
    for j, (ax, level) in enumerate(zip(axes, thresholds, strict=True)):
        np.testing.assert_allclose(ax.lines[0].get_ydata(), f_hat[:, j])
        dashed = sorted(line.get_ydata()[0] for line in ax.lines[1:])
        np.testing.assert_allclose(dashed, [-level, level], atol=0)
        (span,) = ax.patches
        x = span.get_path().transformed(span.get_patch_transform()).vertices[:, 0]
        np.testing.assert_allclose([x.min(), x.max()], [1.0, 1.199], atol=1e-12)
    # the event's own joint (the most distal significant: b) red, the others orange
    colours = [ax.patches[0].get_facecolor()[:3] for ax in axes]
    red, orange = to_rgb("tab:red"), to_rgb("tab:orange")
    np.testing.assert_allclose(colours, [orange, red, orange], atol=1e-12)
    assert contact_thresholds(estimate, (0.0, 0.9)).shape == (3,)


def test_residual_functions_refuse_bad_settings():
    model = panda()
    t, zeros = np.arange(200) * 0.01, np.zeros((200, 7))
    log = ndo_pin.logs.JointLog(t, zeros, zeros, zeros, tuple(model.names[1:]))
    delay_range = r"expected a delay in \[0, [\d.]+\] s \(>= 0, .*got -0.01"
    with pytest.raises(ndo_pin.InvalidInputError, match=delay_range):
        estimate_payload(model, log, zeros, FRAME, delay=-0.01)
    with pytest.raises(ndo_pin.InvalidInputError, match=r"delay \[s\] as a real number"):
        estimate_payload(model, log, zeros, FRAME, delay="0.01")
    with pytest.raises(ndo_pin.InvalidInputError, match="expected a JointLog, got dict"):
        estimate_payload(model, {"t": t}, zeros, FRAME)
    with pytest.raises(ndo_pin.InvalidInputError, match="samples between start 100.0 and end"):
        estimate_payload(model, log, zeros, FRAME, start=100.0)
    estimate = SimpleNamespace(t=t, f_hat=zeros[:, :2])
    with pytest.raises(ndo_pin.InvalidInputError, match=r"hysteresis in \(0, 1\], got 1.5"):
        detect_contacts(estimate, threshold=1.0, hysteresis=1.5)
    with pytest.raises(ndo_pin.InvalidInputError, match="hysteresis as a real number"):
        detect_contacts(estimate, threshold=1.0, hysteresis="half")
    with pytest.raises(ndo_pin.InvalidInputError, match="expected k > 0, got 0"):
        detect_contacts(estimate, quiet=(0.0, 1.0), k=0)
    with pytest.raises(ndo_pin.InvalidInputError, match=r"quiet as \(t0, t1\) \[s\], got \(1.0,\)"):
        detect_contacts(estimate, quiet=(1.0,))
    with pytest.raises(ndo_pin.InvalidInputError, match="an Estimate with t and f_hat, got list"):
        detect_contacts([1.0], threshold=1.0)
    with pytest.raises(ndo_pin.InvalidInputError, match=r"f_hat \(N, nv\) with N >= 2"):
        detect_contacts(SimpleNamespace(t=t, f_hat=zeros[:5]), threshold=1.0)
