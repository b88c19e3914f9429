"""``calibrate_drive_gains`` on a simulated current-driven UR5 (tests/_current.py): gains from
one 2.8 kg load on trajectory A, held-out loads of 1.5 and 4 kg on trajectory B."""

from __future__ import annotations

import warnings

import _current as ur
import numpy as np
import pytest

import ndo_pin
from ndo_pin.errors import InvalidInputError
from ndo_pin.residual import PayloadWarning

MASS, COM = ur.LOADS["calibration"]
CALIBRATED = ("shoulder_lift_joint", "elbow_joint", "wrist_1_joint")  # big load torques


@pytest.fixture(scope="module")
def runs():
    return ur.logs()


@pytest.fixture(scope="module")
def gains(runs):
    return ndo_pin.calibrate_drive_gains(
        ur.nominal(), runs["a_unloaded"], runs["a_loaded"], mass=MASS, frame=ur.FRAME,
        nominal=ur.nominal_gains(),
    )  # fmt: skip


def _payload(runs, name, gains, baseline="b_unloaded"):
    loaded, unloaded = (runs[n].with_drive_gains(gains) for n in (name, baseline))
    return ndo_pin.estimate_payload(
        ur.nominal(),
        loaded,
        ur.observe(runs[name], gains),
        ur.FRAME,
        baseline=(unloaded, ur.observe(runs[baseline], gains)),
    )


def test_gains_within_one_percent_where_the_load_excites_them(gains):
    calibrated = [n for n, c in zip(gains.joint_names, gains.calibrated, strict=True) if c]
    assert set(CALIBRATED) <= set(calibrated)
    error = gains.k / ur.K_TRUE - 1.0
    mask = np.array(gains.calibrated)
    print(
        "k error [%]", np.round(100 * error, 3), "σ [%]", np.round(100 * gains.k_std / gains.k, 3)
    )
    assert np.all(np.abs(error[mask]) < 0.01)
    # the stated σ covers the error (HAC: the residual is correlated over the trajectory)
    assert np.all(np.abs(gains.k - ur.K_TRUE)[mask] < 4.0 * gains.k_std[mask])
    assert np.all(gains.k_std[mask] < 0.005 * gains.k[mask])
    # the others keep the nominal gain, and the result says which
    assert gains.nominal_joints == tuple(n for n in gains.joint_names if n not in calibrated)
    assert "wrist_3_joint" in gains.nominal_joints  # its axis runs 2 cm from the load's COM
    kept = ~mask
    np.testing.assert_array_equal(gains.k[kept], ur.NOMINAL[kept])
    assert np.all(np.isnan(gains.k_std[kept]))
    np.testing.assert_array_equal(gains.offset, 0.0)  # the nominal's: a difference cannot see i₀
    np.testing.assert_allclose(gains.load_com, COM, atol=2e-3)  # estimated with the gains
    assert np.all(gains.load_com_std < 2e-3)


def test_a_known_com_gives_the_same_gains(runs, gains):
    known = ndo_pin.calibrate_drive_gains(
        ur.nominal(), runs["a_unloaded"], runs["a_loaded"], mass=MASS, frame=ur.FRAME, com=COM,
        nominal=ur.nominal_gains(),
    )  # fmt: skip
    mask = np.array(known.calibrated)
    assert np.all(np.abs(known.k / ur.K_TRUE - 1.0)[mask] < 0.01)
    np.testing.assert_array_equal(known.load_com, COM)
    np.testing.assert_array_equal(known.load_com_std, 0.0)


@pytest.mark.parametrize("name", ["b_light", "b_heavy"])
def test_held_out_loads_within_two_percent_after_calibrating(runs, gains, name):
    mass, com = ur.LOADS[name.removeprefix("b_")]
    found = _payload(runs, name, gains)
    nominal = _payload(runs, name, ur.nominal_gains())
    error = found.mass / mass - 1.0
    print(f"{name}: {found.mass:.4f} kg ({100 * error:+.2f} %), COM {found.com}, nominal gains"
          f" {nominal.mass:.4f} kg ({100 * (nominal.mass / mass - 1):+.1f} %)")  # fmt: skip
    assert abs(error) < 0.02 and found.significant
    assert np.linalg.norm(found.com - com) < 0.01
    assert nominal.mass / mass - 1.0 < -0.08  # the maker's gains make every load light


def test_an_unloaded_run_weighs_nothing(runs, gains):
    with pytest.warns(PayloadWarning, match="not distinguishable from zero"):
        found = _payload(runs, "b_unloaded_again", gains)
    assert not found.significant and abs(found.mass) < 3.0 * found.mass_std
    assert abs(found.mass) < 0.01


def test_a_run_that_carries_nothing_is_refused(runs):
    with pytest.raises(InvalidInputError, match="the loaded run carries nothing the currents show"):
        ndo_pin.calibrate_drive_gains(
            ur.nominal(), runs["b_unloaded"], runs["b_unloaded_again"], mass=MASS,
            frame=ur.FRAME, nominal=ur.nominal_gains(),
        )  # fmt: skip


@pytest.mark.parametrize("mass", [1.0, 7.0])
def test_a_mass_that_contradicts_the_data_is_refused(runs, mass):
    with pytest.raises(
        InvalidInputError,
        match=rf"a load mass of {mass:g} kg contradicts the data: .* weighs about 2\.[45]",
    ):
        ndo_pin.calibrate_drive_gains(
            ur.nominal(), runs["a_unloaded"], runs["a_loaded"], mass=mass, frame=ur.FRAME,
            nominal=ur.nominal_gains(),
        )  # fmt: skip


def test_runs_of_different_trajectories_are_refused(runs):
    with pytest.raises(InvalidInputError, match="expected two runs of the same trajectory"):
        ndo_pin.calibrate_drive_gains(
            ur.nominal(), runs["a_unloaded"], runs["b_light"], mass=1.5, frame=ur.FRAME,
            nominal=ur.nominal_gains(),
        )  # fmt: skip


def test_bad_arguments_say_what_was_expected(runs):
    model, unloaded, loaded = ur.nominal(), runs["a_unloaded"], runs["a_loaded"]
    nominal = ur.nominal_gains()
    with pytest.raises(InvalidInputError, match=r"expected a load mass > 0 \[kg\], got -1"):
        ndo_pin.calibrate_drive_gains(model, unloaded, loaded, mass=-1, frame=ur.FRAME)
    with pytest.raises(InvalidInputError, match="expected frame as the name of a frame"):
        ndo_pin.calibrate_drive_gains(model, unloaded, loaded, mass=MASS, frame="nowhere")
    torques = loaded.with_drive_gains(nominal)
    torques = ndo_pin.JointLog.from_arrays(torques.t, torques.q, torques.tau, torques.dq,
                                           torques.joint_names, source="torques.csv")  # fmt: skip
    with pytest.raises(InvalidInputError, match=r"torques.csv: expected motor currents \[A\] in"
                       " the loaded run"):  # fmt: skip
        ndo_pin.calibrate_drive_gains(model, unloaded, torques, mass=MASS, frame=ur.FRAME)
    with pytest.raises(InvalidInputError, match="expected the unloaded run as a JointLog"):
        ndo_pin.calibrate_drive_gains(model, "a.csv", loaded, mass=MASS, frame=ur.FRAME)
    with pytest.raises(InvalidInputError, match=r"does not excite the joints \[.*'wrist_3_joint'"
                       r"\] enough to calibrate them, and no nominal gains"):  # fmt: skip
        ndo_pin.calibrate_drive_gains(model, unloaded, loaded, mass=MASS, frame=ur.FRAME)
    with pytest.raises(InvalidInputError, match=r"expected nominal gains > 0"):
        ndo_pin.calibrate_drive_gains(
            model, unloaded, loaded, mass=MASS, frame=ur.FRAME, nominal=[1, 1, 1, 1, 1, -1]
        )
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        short = loaded.rows(0, len(loaded) // 4)
        with pytest.raises(InvalidInputError, match="expected the unloaded run to cover at least"):
            ndo_pin.calibrate_drive_gains(model, short, loaded, mass=MASS, frame=ur.FRAME)
