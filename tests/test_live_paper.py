"""The paper's experiment on a Franka (franky-sim): computed torque with and without the NDO.

The run test waits on real time or longer: franky-sim serves at 1 kHz paced to the wall
clock, in lockstep with the client, and each of the two runs tracks for 3 s (plus the move
to the start and the stop: about 25 s in all here). franky-sim's hand carries 1.5 kg the
model does not know, and its joints have MuJoCo's dry friction and damping.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

import ndo_pin
from ndo_pin.errors import InvalidInputError
from ndo_pin.live.paper import (
    FR3_ARMATURE,
    FR3_HAND,
    FR3_START,
    PaperSetup,
    franka_nominal,
    observer_gain,
    paper_reference,
    run_paper,
)

franky_sim = pytest.importorskip("franky_sim", reason="franky-sim is not installed")
ASSETS = Path(franky_sim.__file__).parent / "assets"


@pytest.fixture(scope="module")
def urdf_model():
    return ndo_pin.load_model(ASSETS / "fr3_clean.urdf")


def test_the_nominal_parts_are_franky_sims_own(urdf_model):
    from franky_sim.base_simulator import RobotParameters

    hand = RobotParameters()
    assert (hand.ee_mass, hand.ee_com) == (FR3_HAND.mass, FR3_HAND.com)
    assert np.diag(np.reshape(hand.ee_inertia, (3, 3))).tolist() == list(FR3_HAND.inertia)
    assert np.count_nonzero(hand.ee_inertia) == 3  # diagonal: principal moments suffice
    root = ET.parse(ASSETS / "fr3.xml").getroot()
    default = root.find(".//default[@class='fr3']/joint").get("armature")
    joints = {j.get("name"): j.get("armature", default) for j in root.iter("joint")}
    assert [float(joints[f"fr3_joint{i}"]) for i in range(1, 8)] == list(FR3_ARMATURE)
    nominal = franka_nominal(urdf_model)
    assert urdf_model.armature.tolist() == [0.0] * 7  # the input is left alone
    np.testing.assert_allclose(
        sum(nominal.inertias[j].mass for j in range(8)),
        sum(urdf_model.inertias[j].mass for j in range(8)) + 0.73,
        atol=1e-12,
    )
    np.testing.assert_array_equal(nominal.armature, FR3_ARMATURE)


def test_the_reference_is_checked_against_the_limits(urdf_model):
    reference = paper_reference(urdf_model)
    t = np.linspace(0.0, 20.0, 20001)
    q, dq, _ = reference.sample(t)
    assert np.all(q > urdf_model.lowerPositionLimit + 0.2)
    assert np.all(q < urdf_model.upperPositionLimit - 0.2)
    assert np.all(np.abs(dq) < 0.5 * urdf_model.velocityLimit)
    np.testing.assert_allclose(q[0], FR3_START, atol=1e-15)
    with pytest.raises(InvalidInputError, match=r"joint joint4's reference -2.356 ± 1.000 rad"):
        paper_reference(urdf_model, amplitude=(0.4, 0.25, 0.3, 1.0, 0.4, 0.3, 0.4))
    with pytest.raises(InvalidInputError, match="joint joint1's peak reference speed"):
        paper_reference(urdf_model, frequency=(2.0, 0.3, 0.25, 0.35, 0.3, 0.4, 0.35))


def test_the_observer_gain_gives_every_joint_the_same_bandwidth(urdf_model):
    import pinocchio as pin

    nominal = franka_nominal(urdf_model)
    Y = observer_gain(nominal, np.array(FR3_START), 30.0)
    M = pin.crba(nominal, nominal.createData(), np.array(FR3_START))
    M = np.triu(M) + np.triu(M, 1).T
    np.testing.assert_allclose(Y @ np.linalg.inv(M), 30.0 * np.eye(7), atol=1e-9)
    np.testing.assert_allclose(Y, Y.T, atol=0.0)


@pytest.fixture(scope="module")
def paper():
    from ndo_pin.errors import MissingDependencyError

    try:
        from ndo_pin.live.franka import Franka
    except MissingDependencyError as exc:  # pragma: no cover - franky has no wheel here
        pytest.skip(str(exc))
    from ndo_pin.live.pushes import SimSpec
    from ndo_pin.live.simserver import TORQUE_DELAY, SimServer

    setup = PaperSetup()
    with SimServer(SimSpec(payload=setup.payload, initial_q=FR3_START)) as sim:
        try:
            arm = Franka(sim.host, torque_delay=TORQUE_DELAY)  # franky-sim's tau_J is late
        except MissingDependencyError as exc:  # pragma: no cover
            pytest.skip(str(exc))
        model = ndo_pin.load_model(ASSETS / "fr3_clean.urdf")
        yield run_paper(arm, franka_nominal(model), setup), model


def test_the_ndo_cuts_the_tracking_error_five_fold_or_more(paper):
    result, _ = paper
    print("tracking RMSE [rad] without", result.without.rmse.round(4), "with NDO",
          result.with_ndo.rmse.round(4), f"norms {result.without.rmse_norm:.4f} /"
          f" {result.with_ndo.rmse_norm:.4f}, ratio {result.ratio:.1f}x")  # fmt: skip
    # Measured with franky-sim in lockstep (the same idle or loaded): 0.115 rad without,
    # 0.013 rad with the NDO, 8.8x (8.6x before lockstep on a loaded machine, 9.4x before
    # tau_J was aligned by torque_delay).
    assert result.ratio >= 5.0, (result.without.rmse, result.with_ndo.rmse)
    assert 8.0 < result.ratio < 9.6  # docs/live.md's 8.8x
    assert result.without.rmse_norm > 0.05  # the payload and friction are felt without it
    # The compensated run's f̂ holds the payload's weight on the joints that carry it
    # (joints 2 and 4: several N·m, sign as gravity pulls).
    window = result.with_ndo.t > 1.0
    assert np.all(np.abs(result.with_ndo.f_hat[window][:, [1, 3]]).mean(axis=0) > 2.0)


def test_both_runs_stay_within_the_fr3_limits(paper):
    result, model = paper
    for run in (result.without, result.with_ndo):
        assert np.all(run.tau_peak < 0.7 * model.effortLimit), run.tau_peak
        assert np.all(run.q > model.lowerPositionLimit) and np.all(run.q < model.upperPositionLimit)
        assert np.all(np.abs(run.q_d - run.q).max(axis=0) < 0.5)  # [rad]
