"""The bundled arm, load_model and the physical validation Pinocchio does not do."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import ndo_pin
from ndo_pin.models.arm3r import Arm3RParameters, arm3r_urdf
from ndo_pin.models.loading import bundled_urdf_path

ROOT = Path(__file__).resolve().parents[1]
SOURCE_URDF = ROOT / "urdf" / "arm3r.urdf"


def test_committed_urdf_is_the_generated_one_and_is_shipped():
    generated = arm3r_urdf()
    assert SOURCE_URDF.read_text() == generated
    assert bundled_urdf_path("arm3r").read_text() == generated


def test_bundled_arm_matches_table_1(arm3r):
    assert (arm3r.nq, arm3r.nv) == (3, 3)
    masses = [arm3r.inertias[j].mass for j in range(1, 4)]
    np.testing.assert_allclose(masses, [2.0, 2.0, 2.0], rtol=0, atol=1e-12)
    levers = np.array([arm3r.inertias[j].lever for j in range(1, 4)])
    np.testing.assert_allclose(levers, [[0, 0, 0.5], [0.5, 0, 0], [0.5, 0, 0]], atol=1e-12)
    link2 = np.array(arm3r.inertias[2].inertia)
    np.testing.assert_allclose(np.diag(link2), [0.0025, 0.166, 0.166], atol=1e-12)
    # Joint 1 yaws about z, joints 2 and 3 pitch about parallel horizontal axes.
    data = arm3r.createData()
    axes = pin.computeJointJacobians(arm3r, data, np.zeros(3))[3:].T  # world joint axes
    np.testing.assert_allclose(np.abs(axes[0]), [0, 0, 1], atol=1e-12)
    np.testing.assert_allclose(axes[1], axes[2], atol=1e-12)
    assert abs(axes[1][2]) < 1e-12


def test_tip_frame_at_end_of_link3_and_q2_raises_it(arm3r):
    data = arm3r.createData()
    tip = arm3r.getFrameId("tip")
    pin.framesForwardKinematics(arm3r, data, np.array([0.0, 0.3, 0.0]))
    np.testing.assert_allclose(
        data.oMf[tip].translation, [2 * math.cos(0.3), 0.0, 1.0 + 2 * math.sin(0.3)], atol=1e-12
    )


def test_mass_matrix_well_conditioned_everywhere_arm_straight_up_included(arm3r):
    data = arm3r.createData()
    up = np.array([0.0, math.pi / 2, 0.0])
    grid = [
        np.array([0.0, a, b]) for a in np.linspace(-2, 2, 21) for b in np.linspace(-2.5, 2.5, 21)
    ]
    conditions = [np.linalg.cond(pin.crba(arm3r, data, q)) for q in [up, *grid]]
    assert np.linalg.cond(pin.crba(arm3r, data, up)) < 60  # measured 44
    assert max(conditions) < 200


def test_no_zero_principal_moment_and_mujoco_agrees():
    mujoco = pytest.importorskip("mujoco", reason="MuJoCo is the second engine checked")
    mj_model = mujoco.MjModel.from_xml_string(SOURCE_URDF.read_text())
    assert np.all(mj_model.body_inertia[1:] > 0)
    mj_data = mujoco.MjData(mj_model)
    model = ndo_pin.load_model("arm3r")
    data = model.createData()
    for q in (np.array([0.3, 0.7, -1.1]), np.array([0.0, math.pi / 2, 0.0])):
        mj_data.qpos[:] = q
        mujoco.mj_forward(mj_model, mj_data)
        mass = np.zeros((3, 3))
        mujoco.mj_fullM(mj_model, mj_data, mass)
        np.testing.assert_allclose(mass, pin.crba(model, data, q), rtol=0, atol=1e-12)
        np.testing.assert_allclose(
            mj_data.qfrc_bias, pin.computeGeneralizedGravity(model, data, q), atol=1e-10
        )


def test_yourdfpy_reads_it_back():
    yourdfpy = pytest.importorskip("yourdfpy")
    robot = yourdfpy.URDF.load(str(SOURCE_URDF), load_meshes=False)
    assert sorted(robot.joint_names) == ["joint1", "joint2", "joint3", "tip_joint"]


def test_generator_for_other_parameters(tmp_path):
    params = Arm3RParameters(lengths=(0.5, 0.8, 0.6), masses=(3.0, 1.5, 1.0))
    path = tmp_path / "short.urdf"
    path.write_text(arm3r_urdf(params))
    model = ndo_pin.load_model(path)
    data = model.createData()
    pin.framesForwardKinematics(model, data, np.zeros(3))
    np.testing.assert_allclose(data.oMf[model.getFrameId("tip")].translation, [1.4, 0, 0.5])


@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_example_robot_data_names(name):
    model = ndo_pin.load_model(name)
    assert model.nv == {"ur5": 6, "panda": 9}[name]


def test_accepts_pathlike_and_model(arm3r):
    assert ndo_pin.load_model(SOURCE_URDF).nv == 3
    assert ndo_pin.load_model(arm3r) is arm3r


def _write(tmp_path, text, name="bad.urdf"):
    path = tmp_path / name
    path.write_text(text)
    return path


def _edited(old, new):
    text = SOURCE_URDF.read_text()
    assert old in text
    return text.replace(old, new, 1)


def test_missing_file(tmp_path):
    missing = tmp_path / "nope.urdf"
    with pytest.raises(ndo_pin.ModelNotFoundError, match="nope.urdf.*does not exist"):
        ndo_pin.load_model(missing)


def test_malformed_xml(tmp_path):
    path = _write(tmp_path, "<robot name='x'><link name='a'></robot>")
    with pytest.raises(ndo_pin.UrdfError, match=r"bad.urdf: malformed XML: mismatched tag: line 1"):
        ndo_pin.load_model(path)


def test_joint_naming_a_missing_link(tmp_path):
    path = _write(tmp_path, _edited('<child link="link3"/>', '<child link="link9"/>'))
    with pytest.raises(
        ndo_pin.UrdfError, match="joint 'joint3' has child link 'link9', which does not exist"
    ):
        ndo_pin.load_model(path)


def test_negative_mass(tmp_path):
    path = _write(tmp_path, _edited('<mass value="2.0"/>', '<mass value="-2.0"/>'))
    with pytest.raises(
        ndo_pin.UrdfError, match=r"link 'link1' <inertial>: mass must be a finite number >= 0"
    ):
        ndo_pin.load_model(path)


def test_inertia_violating_triangle_inequality(tmp_path):
    text = _edited(
        'ixx="0.166" ixy="0.0" ixz="0.0" iyy="0.166" iyz="0.0" izz="0.166"',
        'ixx="0.01" ixy="0.0" ixz="0.0" iyy="0.01" iyz="0.0" izz="0.166"',
    )
    path = _write(tmp_path, text)
    with pytest.warns(ndo_pin.NdoWarning, match="link 'link1'.*triangle inequality.* by 88 % of c"):
        model = ndo_pin.load_model(path)
    np.testing.assert_allclose(np.diag(model.inertias[1].inertia), [0.01, 0.01, 0.166], atol=0)
    with pytest.raises(ndo_pin.UrdfError, match="link 'link1'.*triangle inequality.*strict=True"):
        ndo_pin.load_model(path, strict=True)


def test_thin_rod_zero_moment_warns(tmp_path):
    text = _edited('ixx="0.0025"', 'ixx="0.0"')
    with pytest.warns(ndo_pin.NdoWarning, match=r"link 'link2'.*zero principal moment.*\[0, 0.166"):
        ndo_pin.load_model(_write(tmp_path, text))


def test_pinocchio_parser_error_is_captured(tmp_path):
    text = _edited('type="revolute"', 'type="wobbly"')
    with pytest.raises(
        ndo_pin.UrdfError,
        match=r"bad.urdf: Pinocchio could not build a model: "
        r"Joint \[joint1\] has no known type \[wobbly\]",
    ):
        ndo_pin.load_model(_write(tmp_path, text))


def test_unknown_name_lists_valid_ones():
    with pytest.raises(
        ndo_pin.UnknownRobotError, match=r"bundled model \['arm3r'\].*got 'ur55'; did you mean"
    ) as caught:
        ndo_pin.load_model("ur55")
    assert "'ur5'" in str(caught.value) and len(str(caught.value)) < 250  # not all 70 names


def test_a_name_in_another_case_loads_the_robot_of_that_name():
    from ndo_pin.models.loading import robot_name

    assert robot_name("UR5") == "ur5" and robot_name("Panda") == "panda"
    assert robot_name("Panda_Arm") == "panda_arm" and robot_name("ARM3R") == "arm3r"
    assert ndo_pin.load_model("UR5").nv == 6
    with pytest.raises(ndo_pin.UnknownRobotError, match=r"got 'pandas'; did you mean 'panda'"):
        robot_name("pandas")
    with pytest.raises(ndo_pin.UnknownRobotError, match=r"got 'zzzz' \(\d+ known names, e\.g\."):
        robot_name("zzzz")


def test_model_with_indefinite_mass_matrix_is_rejected(arm3r):
    broken = arm3r.copy()
    inertia = broken.inertias[3]
    broken.inertias[3] = pin.Inertia(-1.0, inertia.lever, inertia.inertia)
    with pytest.raises(ndo_pin.ModelError, match="joint3.*mass must be a finite number >= 0"):
        ndo_pin.load_model(broken)


def _rotated(moments, rpy=(0.3, -0.7, 1.1)):
    rotation = pin.rpy.rpyToMatrix(*rpy)
    return rotation @ np.diag(moments) @ rotation.T


@pytest.mark.parametrize(
    ("mass", "moments", "error", "warning"),
    [
        (2.0, [1.0, 2.0, 2.5], None, None),
        (2.0, [1.0, 1.0, 2.0], None, None),  # a + b = c exactly (the identified UR10e)
        (2.0, [1.0, 1.0, 2.5], None, r"triangle inequality a \+ b >= c by 20 % of c"),
        (2.0, [0.0, 1.0, 1.0], None, "a zero principal moment"),
        (2.0, [-1e-35, 1.0, 1.0], None, "a zero principal moment"),  # printed noise
        (2.0, [-1e-3, 1.0, 1.0], "positive semidefinite, principal moments are", None),
        (0.0, [1.0, 1.0, 1.0], None, "a massless body"),
        (2.0, [1e308, 1e308, 1e308], None, None),  # no overflow in the eigenvalues
    ],
)
def test_judge_inertia_closed_forms(mass, moments, error, warning):
    """Principal moments of R·diag·Rᵀ are the diagonal (ascending), and the verdict is the
    one the levels define; the amount of a triangle violation is (c − a − b)/c."""
    from ndo_pin.models.inertia import judge_inertia

    diagonal = np.diag(moments).astype(float)
    inertia = diagonal if max(moments) > 1e300 else _rotated(moments)
    verdict = judge_inertia(mass, inertia)
    assert (verdict.error is None) == (error is None)
    assert (verdict.warning is None) == (warning is None)
    if error:
        assert re.search(error, verdict.error)
    if warning:
        assert re.search(warning, verdict.warning)
    np.testing.assert_allclose(verdict.moments, sorted(moments), rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize(
    ("mass", "inertia", "error"),
    [
        (math.nan, np.eye(3), "mass must be a finite number >= 0, got nan"),
        (-1.0, np.eye(3), "mass must be a finite number >= 0, got -1.0"),
        (1.0, np.diag([1.0, math.inf, 1.0]), "inertia has non-finite entries"),
        (1.0, np.array([[1.0, 0.5, 0], [0, 1.0, 0], [0, 0, 1.0]]), "not symmetric"),
    ],
)
def test_judge_inertia_impossible_values(mass, inertia, error):
    from ndo_pin.models.inertia import judge_inertia

    verdict = judge_inertia(mass, inertia)
    assert verdict.error == error or error in verdict.error
    assert verdict.warning is None and np.all(np.isnan(verdict.moments))


def test_balanced_inertia_keeps_the_trace_and_clears_the_verdict():
    from ndo_pin.models.inertia import balanced_inertia, judge_inertia

    for moments in ([1.0, 1.0, 2.5], [0.0, 1.0, 1.0]):
        inertia = _rotated(moments)
        balanced = balanced_inertia(inertia)
        np.testing.assert_allclose(balanced, np.eye(3) * sum(moments) / 3, rtol=1e-14)
        np.testing.assert_allclose(np.trace(balanced), np.trace(inertia), rtol=1e-14)
        assert judge_inertia(2.0, balanced)[:2] == (None, None)
        assert judge_inertia(2.0, inertia).warning is not None
