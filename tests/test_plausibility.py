"""Issue 17 item 3: unit mistakes and logs that excite nothing are named, not guessed."""

from __future__ import annotations

import warnings

import numpy as np
import pinocchio as pin
import pytest
from _sines import arm3r_sines

import ndo_pin
from ndo_pin.identification import identify
from ndo_pin.identification.excitation import ExcitationWarning
from ndo_pin.logs.plausibility import UnitWarning


@pytest.fixture(scope="module")
def arm():
    """arm3r on a 3 s, 1 kHz multi-sine with τ = RNEA (the issue-18 reproducer)."""
    return arm3r_sines()


def _log(t, q, tau, dq, names):
    return ndo_pin.JointLog.from_arrays(t, q, tau, dq, names)


def test_positions_in_degrees_are_named(arm):
    model, t, q, dq, tau, names = arm
    with pytest.warns(
        UnitWarning,
        match=r"joint 'joint\d' spans .* far outside its limits .*"
        r"positions in degrees\?",
    ):
        _log(t, np.degrees(q) + 100.0, tau, dq, names).for_model(model)


def test_stamps_in_milliseconds_are_named(arm):
    model, t, q, dq, tau, names = arm
    with pytest.warns(UnitWarning, match=r"median sample period of 1 s .* milliseconds\?"):
        _log(t * 1000.0, q, tau, dq, names).for_model(model)
    with pytest.warns(UnitWarning, match="microseconds or nanoseconds"):
        _log(t * 1e-3, q, tau, dq, names).for_model(model)


def test_a_plausible_log_raises_no_unit_warning(arm):
    model, t, q, dq, tau, names = arm
    with warnings.catch_warnings():
        warnings.simplefilter("error", UnitWarning)
        _log(t, q, tau, dq, names).for_model(model)


def test_currents_taken_for_torques_are_named(arm):
    _, t, q, dq, tau, names = arm
    message = r"currents \(A\) rather than torques \(N·m\)\? .* about 2\d N·m/A"
    with pytest.warns(UnitWarning, match=message):
        identify("arm3r", _log(t, q, tau / 20.0, dq, names), velocity_scale=0.01)


def test_a_standstill_log_warns_and_claims_no_fit(arm):
    """The issue: a standstill log (sensor noise only) returned "15× better than the URDF"."""
    model, t, q, dq, tau, names = arm
    rng = np.random.default_rng(0)
    still_q = np.tile(q[0] + 0.3, (len(t), 1)) + rng.normal(0, 1e-5, q.shape)
    G = pin.computeGeneralizedGravity(model, model.createData(), still_q[0])
    noisy = G + rng.normal(0, 0.05, tau.shape)
    with pytest.warns(ExcitationWarning, match="the logs stand still") as caught:
        found = identify("arm3r", _log(t, still_q, noisy, rng.normal(0, 2e-3, dq.shape), names))
    assert any("distinct poses" in str(w.message) for w in caught)
    assert any("stand still" in text for text in found.report.warnings)
    assert len(found.report.unexcited) > found.report.parameters / 2


def test_velocity_scale_is_reported_and_given_one_kept(arm):
    _, t, q, dq, tau, names = arm
    found = identify("arm3r", _log(t, q, tau, dq, names), velocity_scale=0.02)
    assert found.report.velocity_scale == 0.02 and found.report.velocity_scale_source == "given"
    assert found.friction.velocity_scale == 0.02


def test_the_cli_table_says_when_the_data_do_not_support_the_fit(arm, tmp_path, capsys):
    from ndo_pin.cli import main

    model, t, q, dq, tau, names = arm
    rng = np.random.default_rng(1)
    still_q = np.tile(q[0] + 0.3, (len(t), 1))
    G = pin.computeGeneralizedGravity(model, model.createData(), still_q[0])
    log = _log(t, still_q, G + rng.normal(0, 0.05, tau.shape), rng.normal(0, 2e-3, dq.shape), names)
    log.write_csv(tmp_path / "still.csv")
    status = main(  # the CLI prints warnings itself (one line each)
        [
            "identify",
            str(tmp_path / "still.csv"),
            "--robot",
            "arm3r",
            "--out",
            str(tmp_path / "still.json"),
        ]
    )
    printed = capsys.readouterr().out
    assert status == 0
    assert "NOT SUPPORTED BY THE DATA: the logs stand still" in printed
    assert "v_s = " in printed and "chosen on held-out samples" in printed


def test_estimate_with_friction_names_currents_taken_for_torques(arm, tmp_path, capsys):
    from ndo_pin.cli import main

    _, t, q, dq, tau, names = arm
    _log(t[::5], q[::5], tau[::5] / 20.0, dq[::5], names).write_csv(tmp_path / "amps.csv")
    (tmp_path / "friction.json").write_text(
        '{"coulomb": [1, 1, 1], "viscous": [0.5, 0.5, 0.5]}', encoding="utf-8"
    )
    status = main(
        [
            "estimate",
            str(tmp_path / "amps.csv"),
            "--robot",
            "arm3r",
            "--friction",
            str(tmp_path / "friction.json"),
            "--no-page",
            "--out",
            str(tmp_path / "out"),
        ]
    )
    assert status == 0
    assert "currents (A) rather than torques (N·m)?" in capsys.readouterr().err
