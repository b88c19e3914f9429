"""identify() on seeded logs of a true Panda that differs from its URDF (tests/_robots.py).

Measured here (docs/identification.md quotes it): friction within 5 % per joint, held-out
torque error reduced at least 5× against the nominal URDF, every identified body physically
consistent.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from _logs import TORQUE_OFFSET, record
from _robots import VELOCITY_SCALE, panda

import ndo_pin
from ndo_pin.identification import Identification, identify
from ndo_pin.identification.consistency import pseudo_inertia


def test_friction_within_five_percent(identified, truth):
    _, friction = truth
    found = identified.friction
    coulomb = np.array(found.coulomb) / friction.coulomb - 1.0
    viscous = np.array(found.viscous) / friction.viscous - 1.0
    print(
        "Coulomb error %", np.round(100 * coulomb, 2), "viscous error %", np.round(100 * viscous, 2)
    )
    assert np.abs(coulomb).max() < 0.05
    assert np.abs(viscous).max() < 0.05
    assert found.velocity_scale == VELOCITY_SCALE
    # the offset column takes the friction's offset and the log's torque-sensor bias
    offset_error = np.abs(np.subtract(found.offset, np.add(friction.offset, TORQUE_OFFSET)))
    print("offset error [N·m]", np.round(offset_error, 3))
    assert offset_error.max() < 0.1  # joints 2 and 4 trade ~0.05 N·m with gravity terms


def test_held_out_torque_error_reduced_five_times(identified):
    report = identified.report
    ratio = np.array(report.rms_validate_nominal) / np.array(report.rms_validate)
    print("held-out RMS nominal", np.round(report.rms_validate_nominal, 3))
    print("held-out RMS identified", np.round(report.rms_validate, 3), "ratio", np.round(ratio, 1))
    assert ratio.min() >= 5.0
    # near the logs' own white torque noise (0.05 N·m)
    assert max(report.rms_validate) < 0.1


def test_every_body_physically_consistent_and_input_untouched(identified):
    model = identified.model
    for i in range(1, model.njoints):
        assert np.linalg.eigvalsh(pseudo_inertia(model.inertias[i].toDynamicParameters())).min() > 0
    nominal = panda()
    assert model is not nominal
    assert np.all(nominal.armature == 0.0)
    assert np.all(np.asarray(model.armature) > 0.0)


def test_report_names_what_the_data_could_not_tell(identified):
    report = identified.report
    assert report.rank < report.parameters
    assert "panda_joint1.m" in report.unexcited  # the base body's mass moves no torque
    assert report.condition_number > 1.0
    assert "10 Hz" in report.filter
    assert report.samples > 1500  # 20 s at 1 kHz, 0.4 s trimmed, every 10th after the filter


def test_save_load_round_trip(identified, tmp_path):
    path = tmp_path / "identified.json"
    identified.save(path)
    text = json.loads(path.read_text())
    assert text["bodies"][0]["joint"] == "panda_joint1" and "mass" in text["bodies"][0]
    loaded = Identification.load(path, panda())
    for i in range(1, panda().njoints):
        np.testing.assert_allclose(
            loaded.model.inertias[i].toDynamicParameters(),
            identified.model.inertias[i].toDynamicParameters(),
            rtol=1e-12,
        )
    np.testing.assert_allclose(loaded.model.armature, identified.model.armature, rtol=1e-15)
    assert loaded.friction == identified.friction
    assert loaded.report == identified.report
    with pytest.raises(ndo_pin.InvalidInputError, match="expected the joints .* the model has"):
        Identification.load(path, "arm3r")


def test_bad_inputs_say_what_was_expected(truth, tmp_path):
    with pytest.raises(ndo_pin.InvalidInputError, match="expected at least one free-motion log"):
        identify(panda(), [])
    with pytest.raises(ndo_pin.InvalidInputError, match="expected a JointLog, got dict"):
        identify(panda(), [{"t": []}])
    bad = tmp_path / "bad.json"
    bad.write_text("{}")
    with pytest.raises(ndo_pin.InvalidInputError, match="expected an identification file"):
        Identification.load(bad, panda())


def test_the_readme_table_numbers(identified, truth):
    """docs/identification.md "What was measured": Coulomb within 0.7 %, viscous within
    2.7 %, held-out error 37–126× lower (1.0–2.0 → 0.008–0.055 N·m); checked with a margin,
    not to the digit (the SDP's last digits depend on the BLAS)."""
    _, friction = truth
    found, report = identified.friction, identified.report
    np.testing.assert_array_less(np.abs(np.divide(found.coulomb, friction.coulomb) - 1), 0.01)
    np.testing.assert_array_less(np.abs(np.divide(found.viscous, friction.viscous) - 1), 0.035)
    nominal, fitted = np.array(report.rms_validate_nominal), np.array(report.rms_validate)
    ratio = nominal / fitted
    assert 30.0 < ratio.min() and ratio.max() < 150.0
    assert 0.95 < nominal.min() and nominal.max() < 2.1
    assert 0.006 < fitted.min() and fitted.max() < 0.06


def _tiny_log():
    """A still Panda for 1 s at 100 Hz: the settings are checked before any sample is used."""
    t, zeros = np.arange(100) * 0.01, np.zeros((100, 7))
    return ndo_pin.logs.JointLog(t, zeros, zeros, zeros, tuple(panda().names[1:]))


def test_identify_refuses_bad_settings():
    with pytest.raises(ndo_pin.InvalidInputError, match=r"regularization >= 0 \[N·m²\], got -1"):
        identify(panda(), [_tiny_log()], regularization=-1.0)
    with pytest.raises(ndo_pin.InvalidInputError, match=r"regularization \[N·m²\] as a real"):
        identify(panda(), [_tiny_log()], regularization="1e-6")
    with pytest.raises(ndo_pin.InvalidInputError, match="expected something to identify"):
        identify(panda(), [_tiny_log()], friction=None, armature=False, inertia=False)


def test_parallel_filtering_beats_filtering_the_signals_first(truth):
    """docs/identification.md §2: on the 20 s free-motion log, plain least squares on rows
    built from low-passed q̇, q̈ (``filter_motion``) misses Coulomb by up to ~7 % and viscous
    by up to ~60 %; the same least squares on rows filtered in parallel is within 1 % / 3 %."""
    from ndo_pin.identification.filtering import filter_motion, log_rate, lowpass
    from ndo_pin.identification.parallel import filtered_rows
    from ndo_pin.identification.regressor import Terms, regressor
    from ndo_pin.logs import configuration

    true, friction = truth
    model = panda()
    log = record(true, friction, 20.0, seed=1).for_model(model)  # the fit log of `identified`
    data, terms = model.createData(), Terms(velocity_scale=VELOCITY_SCALE)

    def errors(W, y):
        theta = np.linalg.lstsq(W, y, rcond=None)[0][10 * 7 :]  # armature, viscous, Coulomb, ...
        return (
            np.abs(theta[14:21] / friction.coulomb - 1).max(),
            np.abs(theta[7:14] / friction.viscous - 1).max(),
        )

    motion = filter_motion(log.t, log.q, log.dq, cutoff=10.0, stride=10)
    held = np.array(log.tau)
    held[1:] = 0.5 * (held[1:] + held[:-1])  # the torque matched to a central difference
    tau = lowpass(held, 10.0, log_rate(log.t, 10.0))[motion.index]
    W, known = regressor(model, data, terms, configuration(model, motion.q), motion.dq, motion.ddq)
    coulomb, viscous = errors(W, tau.reshape(-1) - known)
    print(f"filtered first: Coulomb {100 * coulomb:.1f} %, viscous {100 * viscous:.1f} %")
    assert coulomb > 0.04 and viscous > 0.3
    rows = list(filtered_rows(model, data, terms, log.t, log.q, log.dq, log.tau, cutoff=10.0))
    coulomb, viscous = errors(np.vstack([W for W, _ in rows]), np.concatenate([y for _, y in rows]))
    print(f"in parallel: Coulomb {100 * coulomb:.1f} %, viscous {100 * viscous:.1f} %")
    assert coulomb < 0.01 and viscous < 0.035
