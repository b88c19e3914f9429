"""URDFs as real robots ship them, and the URDF defects of issue 10: crashes (cycles, huge
trees, huge models), silent loss (numbers urdfdom reads differently), valid files refused
(ROS blocks), latin-1 names, and the two levels of validation."""

from __future__ import annotations

import contextlib
import io
import re
import warnings
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import ndo_pin
from ndo_pin.errors import ModelError, NdoWarning, UrdfError
from ndo_pin.models import MAX_DEPTH, MAX_DOF, MAX_LINKS, MAX_URDF_BYTES, PANDA_FINGER_JOINTS
from ndo_pin.models.urdf_inertials import check_against_file, read_inertials, urdf_number
from ndo_pin.models.urdf_tree import read_urdf

ARM3R = (Path(__file__).resolve().parents[1] / "urdf" / "arm3r.urdf").read_text()
# Every arm example-robot-data ships (its legged robots, humanoids and mobile bases are not).
ARMS = [
    "asr_twodof", "baxter", "bluevolta_bravo7_no_ee", "bravo7_no_ee", "double_pendulum",
    "double_pendulum_continuous", "double_pendulum_simple", "falcon_bravo7_no_ee", "finger_edu",
    "kinova", "panda", "panda_collision", "so100", "so101", "talos_arm", "ur10", "ur10_limited",
    "ur3", "ur3_gripper", "ur3_limited", "ur5", "ur5_gripper", "ur5_limited", "xarm7", "z1",
]  # fmt: skip
GRIPPER_ARMS = ["bravo7_gripper", "bluevolta_bravo7_gripper", "falcon_bravo7_gripper"]


def _write(tmp_path, text, name="robot.urdf", encoding="utf-8"):
    path = tmp_path / name
    path.write_bytes(text.encode(encoding))
    return path


def _edited(old, new, text=ARM3R):
    assert old in text
    return text.replace(old, new, 1)


def _chain(n, movable=True):
    inertial = (
        '<inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0"'
        ' izz="0.1"/></inertial>'
    )
    kind = "revolute" if movable else "fixed"
    parts = ['<robot name="chain">', '<link name="l0"/>']
    for i in range(1, n + 1):
        parts.append(f'<link name="l{i}">{inertial}</link>')
        parts.append(
            f'<joint name="j{i}" type="{kind}"><parent link="l{i - 1}"/><child link="l{i}"/>'
            '<origin xyz="0 0 0.1"/><axis xyz="0 1 0"/>'
            '<limit effort="1" velocity="1" lower="-1" upper="1"/></joint>'
        )
    return "".join(parts) + "</robot>"


# -- crashes ------------------------------------------------------------------------------


def test_joint_cycle_is_refused_before_pinocchio_segfaults(tmp_path):
    cycle = (
        '<joint name="loop" type="revolute"><parent link="link3"/><child link="link1"/>'
        '<axis xyz="0 1 0"/><limit effort="1" velocity="1" lower="-1" upper="1"/></joint>'
    )
    path = _write(tmp_path, _edited("</robot>", cycle + "</robot>"))
    with pytest.raises(UrdfError, match="link 'link1' has two parents: joint 'joint1'.*'loop'"):
        ndo_pin.load_model(path)


def test_a_cycle_without_root_and_a_detached_cycle(tmp_path):
    joint = '<joint name="{}" type="fixed"><parent link="{}"/><child link="{}"/></joint>'
    links = '<link name="a"/><link name="b"/>'
    both = joint.format("ab", "a", "b") + joint.format("ba", "b", "a")
    with pytest.raises(UrdfError, match="one root link, got none: the joints form a cycle"):
        ndo_pin.load_model(_write(tmp_path, f'<robot name="r">{links}{both}</robot>'))
    detached = f'<robot name="r"><link name="root"/>{links}{both}</robot>'
    with pytest.raises(UrdfError, match="cycle through links a, b"):
        ndo_pin.load_model(_write(tmp_path, detached))
    two_roots = f'<robot name="r"><link name="root"/>{links}{joint.format("ab", "a", "b")}'
    with pytest.raises(UrdfError, match="one root link .* got 2: root, a"):
        ndo_pin.load_model(_write(tmp_path, two_roots + "</robot>"))


def test_tree_size_and_depth_bounds(tmp_path):
    with pytest.raises(UrdfError, match=f"at most {MAX_LINKS} links, got 5001"):
        ndo_pin.load_model(_write(tmp_path, _chain(5000, movable=False)))
    with pytest.raises(UrdfError, match=f"at most {MAX_DEPTH} links deep, link 'l{MAX_DEPTH}'"):
        ndo_pin.load_model(_write(tmp_path, _chain(MAX_DEPTH + 10, movable=False)))


def test_models_above_the_dof_bound_are_refused_before_create_data(tmp_path):
    path = _write(tmp_path, _chain(MAX_DOF + 1))
    with pytest.raises(ModelError, match=f"at most {MAX_DOF} degrees of freedom, got nv=129"):
        ndo_pin.load_model(path)
    model = pin.buildModelFromUrdf(str(_write(tmp_path, _chain(1000))))  # 1,000 DOF
    with pytest.raises(ModelError, match="at most 128 degrees of freedom, got nv=1000"):
        ndo_pin.NonlinearDisturbanceObserver(model)
    assert ndo_pin.load_model(_write(tmp_path, _chain(MAX_DOF))).nv == MAX_DOF


def test_file_size_bound_and_comments_never_reach_pinocchio(tmp_path):
    big = _edited("</robot>", "<!--" + "x" * MAX_URDF_BYTES + "--></robot>")
    with pytest.raises(UrdfError, match=f"at most {MAX_URDF_BYTES:,} bytes, got 10,00"):
        ndo_pin.load_model(_write(tmp_path, big))
    # A 4 MB comment is dropped by the linear ElementTree parse (Pinocchio's reader would
    # take seconds on it: its time grows with the square of the comment's size).
    commented = _edited("</robot>", "<!--" + "x" * 4_000_000 + "--></robot>")
    assert ndo_pin.load_model(_write(tmp_path, commented)).nv == 3


# -- silent loss of data ------------------------------------------------------------------


@pytest.mark.parametrize(
    ("old", "new", "attribute"),
    [
        ('<mass value="2.0"/>', '<mass value=" 2.0 "/>', "<mass value>"),
        ('<mass value="2.0"/>', '<mass value="2.0 "/>', "<mass value>"),
        ('<mass value="2.0"/>', '<mass value="1_000"/>', "<mass value>"),
        ('<mass value="2.0"/>', '<mass value="nan"/>', "<mass value>"),
        ('<mass value="2.0"/>', '<mass value="inf"/>', "<mass value>"),
        ('<mass value="2.0"/>', '<mass value="abc"/>', "<mass value>"),
        ('<mass value="2.0"/>', '<mass value=""/>', "<mass value>"),
        ('<mass value="2.0"/>', '<mass value="1,0"/>', "<mass value>"),
        ('<mass value="2.0"/>', '<mass value="1e400"/>', "<mass value>"),
        ('ixx="0.166"', 'ixx="0x10"', "<inertia ixx>"),
        ('<origin xyz="0.0 0.0 0.5"', '<origin xyz="nan 0 0"', "<origin xyz>"),
        ('<origin xyz="0.0 0.0 0.5"', '<origin xyz="0,0,0.5"', "<origin xyz>"),
    ],
)
def test_numbers_urdfdom_cannot_read_are_refused_naming_link_and_value(
    tmp_path, old, new, attribute
):
    path = _write(tmp_path, _edited(old, new))
    value = re.search(r'="([^"]*)"', new).group(1)
    with pytest.raises(
        UrdfError,
        match=rf"link 'link1' <inertial>: expected {attribute} .*{re.escape(repr(value))}",
    ):
        ndo_pin.load_model(path)


def test_urdf_number_follows_the_cpp_stream():
    assert urdf_number(" 2.5") == 2.5 and urdf_number("+.5e1") == 5.0 and urdf_number("1.") == 1
    for bad in (" 2.0 ", "1_000", "nan", "inf", "", "1,0", "0x10", "1e400", "1e-400", "5e", "٣"):
        assert urdf_number(bad) is None, bad
    assert urdf_number("1e-310") == 1e-310  # subnormal, still read


def test_dtd_entities_are_refused(tmp_path):
    text = ARM3R.replace('<mass value="2.0"/>', '<mass value="&m;"/>', 1)
    text = text.replace("<robot ", '<!DOCTYPE robot [<!ENTITY m "2.0">]>\n<robot ', 1)
    with pytest.raises(UrdfError, match="without DTD entity declarations"):
        ndo_pin.load_model(_write(tmp_path, text))


def test_the_built_model_is_checked_against_the_file(tmp_path):
    # A model built from one file compared with another file's inertials: the backstop for
    # any difference between the two parsers.
    heavier = _write(tmp_path, _edited('<mass value="2.0"/>', '<mass value="2.5"/>'))
    root = read_urdf(heavier)
    model = pin.buildModelFromXML(ARM3R)
    with pytest.raises(UrdfError, match=r"joint 'joint1' \(links 'link1'\) has mass 2 kg in the"):
        check_against_file(model, read_inertials(root, heavier), heavier)
    check_against_file(model, read_inertials(read_urdf(_write(tmp_path, ARM3R)), "x"), "x")


# -- valid input refused ------------------------------------------------------------------

ROS_BLOCKS = """
  <transmission name="trans1">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="joint1">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="motor1"><mechanicalReduction>50</mechanicalReduction></actuator>
  </transmission>
  <gazebo reference="link1"><material>Gazebo/Grey</material></gazebo>
  <gazebo><plugin name="ros2_control" filename="libgazebo_ros2_control.so"/></gazebo>
  <ros2_control name="arm" type="system">
    <hardware><plugin>mock_components/GenericSystem</plugin></hardware>
    <joint name="joint2">
      <command_interface name="effort"/><state_interface name="position"/>
    </joint>
  </ros2_control>
</robot>"""


def test_ros_urdf_with_transmission_gazebo_ros2_control_loads(tmp_path):
    model = ndo_pin.load_model(_write(tmp_path, _edited("</robot>", ROS_BLOCKS)))
    plain = ndo_pin.load_model("arm3r")
    assert list(model.names) == list(plain.names)
    for j in range(1, model.njoints):
        np.testing.assert_allclose(model.inertias[j].matrix(), plain.inertias[j].matrix(), atol=0)


@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_example_robot_data_urdf_with_ros_blocks(tmp_path, name):
    model = ndo_pin.load_model(name)
    joint = model.names[1]
    from example_robot_data.robots_loader import ROBOTS, getModelPath

    loader = ROBOTS[name]
    sub = str(Path(loader.path) / loader.urdf_subpath / loader.urdf_filename)
    text = (Path(getModelPath(sub)) / sub).read_text()
    text = text.replace("</robot>", ROS_BLOCKS.replace("joint1", joint).replace("link1", "x"))
    assert ndo_pin.load_model(_write(tmp_path, text.replace("joint2", joint))).nv == model.nv


def test_cassie_is_a_clear_error():
    with pytest.raises(ModelError, match="knows 'cassie' but cannot load it here: ImportError"):
        ndo_pin.load_model("cassie")


def test_latin1_names_are_stored_as_valid_utf8(tmp_path):
    declaration = "<?xml version='1.0' encoding='utf-8'?>"
    text = _edited(declaration, '<?xml version="1.0" encoding="ISO-8859-1"?>')
    text = text.replace("link3", "bras_é")
    model = ndo_pin.load_model(_write(tmp_path, text, encoding="latin-1"))
    names = [frame.name for frame in model.frames]  # raised UnicodeDecodeError before
    assert "bras_é" in names
    with pytest.raises(ndo_pin.InvalidInputError, match="got 'nope'; has .*bras_é"):
        ndo_pin.estimate_wrench(model, np.zeros(3), np.zeros(3), "nope")
    raw = pin.buildModelFromUrdf(str(tmp_path / "robot.urdf"))  # Pinocchio alone: not UTF-8
    with pytest.raises(ndo_pin.InvalidInputError, match="got 'nope'.*name not UTF-8, load the"):
        ndo_pin.estimate_wrench(raw, np.zeros(3), np.zeros(3), "nope")
    undeclared = _write(tmp_path, ARM3R.replace("link3", "bras_é"), encoding="latin-1")
    with pytest.raises(UrdfError, match="malformed XML: not well-formed"):
        ndo_pin.load_model(undeclared)


@pytest.mark.parametrize("name", ARMS)
def test_every_example_robot_data_arm_loads(name):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", NdoWarning)  # finger_edu has a zero moment
        model = ndo_pin.load_model(name)
    assert model.nv >= 2


@pytest.mark.parametrize("name", GRIPPER_ARMS)
def test_arms_with_massless_grippers_name_the_joints_to_lock(name):
    with pytest.raises(ModelError, match=r"joints \[.*\] move no mass: lock them with") as info:
        ndo_pin.load_model(name)
    locked = re.findall(r"'([^']+)'", re.search(r"lock_joints=(\[.*\])\)", str(info.value))[1])
    assert ndo_pin.load_model(name, lock_joints=locked).nv >= 6  # the arm's own joints


def test_fingerless_panda_keeps_its_frames():
    full = ndo_pin.load_model("panda")
    arm = ndo_pin.load_model("panda", lock_joints=PANDA_FINGER_JOINTS)
    assert (full.nv, arm.nv) == (9, 7)
    assert {f.name for f in full.frames} <= {f.name for f in arm.frames}
    assert ndo_pin.load_model("panda_arm").nv == 7
    opened = ndo_pin.load_model("panda", lock_joints={n: 0.03 for n in PANDA_FINGER_JOINTS})
    data, q = opened.createData(), pin.neutral(opened)
    pin.framesForwardKinematics(opened, data, q)
    left = data.oMf[opened.getFrameId("panda_leftfinger")].translation
    right = data.oMf[opened.getFrameId("panda_rightfinger")].translation
    np.testing.assert_allclose(np.linalg.norm(left - right), 0.06, atol=1e-12)
    assert ndo_pin.NonlinearDisturbanceObserver("panda_arm").model.nv == 7
    from ndo_pin.viz.geometry import load_visual

    visual = load_visual("panda_arm")
    assert visual.model.nv == 7 and len(visual.visual_model.geometryObjects) > 0


@pytest.mark.parametrize(
    ("spec", "match"),
    [
        (["nope"], r"lock_joints among \['panda_joint1'.*got 'nope'"),
        ({"panda_finger_joint1": float("nan")}, "finite position"),
        ({"panda_finger_joint1": "0.1"}, "a number to lock 'panda_finger_joint1' at"),
        (3, "joint names or a"),
    ],
)
def test_bad_lock_joints(spec, match):
    with pytest.raises(ModelError, match=match):
        ndo_pin.load_model("panda", lock_joints=spec)


def test_package_and_relative_mesh_uris(tmp_path):
    (tmp_path / "pkgs" / "my_arm" / "meshes").mkdir(parents=True)
    (tmp_path / "pkgs" / "my_arm" / "meshes" / "a.stl").write_text("solid a\nendsolid a\n")
    (tmp_path / "robot" / "meshes").mkdir(parents=True)
    (tmp_path / "robot" / "meshes" / "b.stl").write_text("solid b\nendsolid b\n")
    text = _edited(
        '<cylinder radius="0.05" length="1.0"/>', '<mesh filename="package://my_arm/meshes/a.stl"/>'
    )
    text = _edited(
        '<cylinder radius="0.05" length="1.0"/>', '<mesh filename="meshes/b.stl"/>', text
    )
    path = _write(tmp_path / "robot", text)
    assert ndo_pin.load_model(path).nv == 3  # meshes are not needed for the dynamics
    assert ndo_pin.load_model(path, package_dirs=[tmp_path / "pkgs"]).nv == 3
    with pytest.raises(UrdfError, match=r"resolve to no file: 'package://my_arm/meshes/a.stl'"):
        ndo_pin.load_model(path, package_dirs=[tmp_path])


# -- validation in two levels ---------------------------------------------------------------


def test_impossible_inertias_are_errors(tmp_path):
    indefinite = _edited('ixy="0.0"', 'ixy="0.5"')
    with pytest.raises(UrdfError, match="link 'link1'.*positive semidefinite"):
        ndo_pin.load_model(_write(tmp_path, indefinite))


@pytest.mark.parametrize(
    ("old", "new"),
    [
        ('<mass value="2.0"/>', '<mass value="1e308"/>'),
        ('ixx="0.166" ixy="0.0" ixz="0.0" iyy="0.166" iyz="0.0" izz="0.166"',
         'ixx="1e308" ixy="0.0" ixz="0.0" iyy="1e308" iyz="0.0" izz="1e308"'),
        ('<origin xyz="0.0 0.0 1.0"', '<origin xyz="1e300 0.0 1.0"'),
    ],
)  # fmt: skip
def test_overflowing_values_are_model_errors_not_linalg_errors(tmp_path, old, new):
    with pytest.raises(ModelError, match="finite mass matrix M"):
        ndo_pin.load_model(_write(tmp_path, _edited(old, new)))


def test_lower_limit_above_upper_is_refused(tmp_path):
    path = _write(tmp_path, _edited('lower="-2.0" upper="2.0"', 'lower="2.0" upper="-2.0"'))
    with pytest.raises(ModelError, match="joint 'joint2' has lower limit 2.0 above its upper"):
        ndo_pin.load_model(path)


def test_warnings_strict_and_balance(tmp_path):
    text = _edited(
        'ixx="0.166" ixy="0.0" ixz="0.0" iyy="0.166" iyz="0.0" izz="0.166"',
        'ixx="0.01" ixy="0.0" ixz="0.0" iyy="0.02" iyz="0.0" izz="0.0301"',
    )
    path = _write(tmp_path, text)
    with pytest.warns(NdoWarning, match=r"link 'link1'.* by 0.332 % of c") as record:
        ndo_pin.load_model(path)
    assert record[0].filename == __file__  # the warning points at the caller
    assert issubclass(NdoWarning, UserWarning)
    with pytest.raises(UrdfError, match="triangle inequality.*strict=True"):
        ndo_pin.load_model(path, strict=True)
    with warnings.catch_warnings():
        warnings.simplefilter("error", NdoWarning)
        balanced = ndo_pin.load_model(path, balance_inertia=True, strict=True)
    body = balanced.inertias[1]
    np.testing.assert_allclose(np.array(body.inertia), np.eye(3) * 0.0601 / 3, rtol=1e-12)
    assert body.mass == 2.0
    np.testing.assert_allclose(body.lever, [0, 0, 0.5], atol=0)


def test_balance_of_a_built_model_copies_it(arm3r):
    broken = arm3r.copy()
    broken.inertias[2] = pin.Inertia(2.0, np.zeros(3), np.diag([0.01, 0.01, 0.1]))
    with pytest.warns(NdoWarning, match="body of joint 'joint2'.* by 80 % of c"):
        assert ndo_pin.load_model(broken) is broken
    fixed = ndo_pin.load_model(broken, balance_inertia=True)
    np.testing.assert_allclose(np.array(fixed.inertias[2].inertia), np.eye(3) * 0.04, rtol=1e-12)
    np.testing.assert_allclose(np.diag(broken.inertias[2].inertia), [0.01, 0.01, 0.1], atol=0)


@pytest.mark.parametrize(
    ("moments", "verdict"),
    [
        ("0.01 0.02 0.0301", r"by 0.332 % of c"),
        ("0.0 0.166 0.166", r"a zero principal moment"),
    ],
)
def test_file_and_built_model_get_one_verdict_and_one_repair(tmp_path, moments, verdict):
    """The link judged in the file and the same body judged in the built model: one verdict
    (the same principal moments and amount) and one balanced inertia, either way."""
    ixx, iyy, izz = moments.split()
    path = _write(
        tmp_path,
        _edited(
            'ixx="0.166" ixy="0.0" ixz="0.0" iyy="0.166" iyz="0.0" izz="0.166"',
            f'ixx="{ixx}" ixy="0.0" ixz="0.0" iyy="{iyy}" iyz="0.0" izz="{izz}"',
        ),
    )
    with pytest.warns(NdoWarning, match=verdict) as from_file:
        model = ndo_pin.load_model(path)
    with pytest.warns(NdoWarning, match=verdict) as from_model:
        ndo_pin.load_model(model)
    said = [str(w.message).split(": ", 2)[-1] for w in (from_file[0], from_model[0])]
    assert said[0] == said[1]
    with warnings.catch_warnings():
        warnings.simplefilter("error", NdoWarning)
        file_balanced = ndo_pin.load_model(path, balance_inertia=True, strict=True)
        model_balanced = ndo_pin.load_model(model, balance_inertia=True, strict=True)
    np.testing.assert_array_equal(
        file_balanced.inertias[1].matrix(), model_balanced.inertias[1].matrix()
    )


@pytest.mark.parametrize(
    ("spec", "nv", "match"),
    [
        ("panda_joint7", 6, None),
        (["panda_joint7", "panda_finger_joint1"], 6, None),
        ({"panda_finger_joint1": 0.03, "panda_joint7": 0.3}, 6, None),
        (3, None, "joint names or a"),
        ([True], None, r"joint names \(strings\)"),
        (["nope"], None, r"lock_joints among \['panda_joint1'.*got 'nope'"),
    ],
)
def test_lock_joints_added_to_a_reduced_name(spec, nv, match):
    """``panda_arm`` plus the caller's lock_joints: the same parser and errors as for
    ``panda``, the fingers always locked (a position given for a finger is used)."""
    if match is not None:
        with pytest.raises(ModelError, match=match):
            ndo_pin.load_model("panda_arm", lock_joints=spec)
        return
    arm = ndo_pin.load_model("panda_arm", lock_joints=spec)
    assert arm.nv == nv and not arm.existJointName("panda_finger_joint1")
    if isinstance(spec, dict):
        full = ndo_pin.load_model("panda", lock_joints=spec | {"panda_finger_joint2": None})
        np.testing.assert_array_equal(arm.inertias[6].matrix(), full.inertias[6].matrix())


def test_readme_states_the_bounds_the_code_has():
    """The Reliability section's numbers are the constants (and the pose count) in force."""
    import inspect

    from ndo_pin.models.validation import check_model

    page = Path(__file__).resolve().parents[1] / "docs" / "reliability.md"
    readme = " ".join(page.read_text(encoding="utf-8").split())
    assert f"at most {MAX_URDF_BYTES // 1_000_000} MB (`MAX_URDF_BYTES`)" in readme
    assert f"at most {MAX_LINKS:,} links (`MAX_LINKS`) and {MAX_DEPTH} levels" in readme
    assert f"Models above {MAX_DOF} DOF (`MAX_DOF`)" in readme
    poses = 1 + inspect.signature(check_model).parameters["n_poses"].default  # + the neutral
    assert f"positive definite or not finite at {poses} poses" in readme


_BAD_INERTIAL = (
    '<inertial><mass value="-1.0"/>'
    '<inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>'
)


def test_an_impossible_link_welded_to_the_fixed_base_only_warns(tmp_path):
    """base_link never moves, so its impossible inertial is a warning (strict: an error);
    the same inertial on the tip, welded to a moving link, is an error."""
    path = _write(
        tmp_path, _edited('<link name="base_link">', f'<link name="base_link">{_BAD_INERTIAL}')
    )
    with pytest.warns(
        NdoWarning,
        match=r"link 'base_link' <inertial>: mass must be a finite.*"
        r"ignored: welded to the fixed base, the link never moves",
    ):
        assert ndo_pin.load_model(path).nv == 3
    with pytest.raises(UrdfError, match=r"'base_link'.*never moves \(strict=True refuses"):
        ndo_pin.load_model(path, strict=True)
    tip = _write(
        tmp_path, _edited('<link name="tip">', f'<link name="tip">{_BAD_INERTIAL}'), "tip.urdf"
    )
    with pytest.raises(
        UrdfError, match=r"link 'tip' <inertial>: mass must be a finite number >= 0, got -1.0$"
    ):
        ndo_pin.load_model(tip)


def test_package_dirs_with_a_built_model_is_refused(arm3r):
    with pytest.raises(
        ModelError, match="package_dirs applies to URDF files, not to a built model"
    ):
        ndo_pin.load_model(arm3r, package_dirs=["."])


@pytest.mark.parametrize("name", ["ur5", "panda", "double_pendulum"])
def test_the_checked_urdf_route_builds_example_robot_datas_own_model(name):
    """For a loader that only reads a URDF, load_model goes through the URDF checks; the
    model it builds is the one example-robot-data's own loader builds, bit for bit."""
    import example_robot_data

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", NdoWarning)
        ours = ndo_pin.load_model(name)
        with contextlib.redirect_stderr(io.StringIO()):
            theirs = example_robot_data.load(name).model
    assert list(ours.names) == list(theirs.names) and (ours.nq, ours.nv) == (theirs.nq, theirs.nv)
    for j in range(1, ours.njoints):
        np.testing.assert_array_equal(ours.inertias[j].matrix(), theirs.inertias[j].matrix())
        np.testing.assert_array_equal(
            ours.jointPlacements[j].homogeneous, theirs.jointPlacements[j].homogeneous
        )
    for field in ("lowerPositionLimit", "upperPositionLimit", "velocityLimit", "armature"):
        np.testing.assert_array_equal(getattr(ours, field), getattr(theirs, field))
