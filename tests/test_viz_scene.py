"""Scene, page and export: validation messages, legend, self-contained HTML, reproduce writer."""

from __future__ import annotations

import base64
import json
import re

import numpy as np
import pinocchio as pin
import pytest
import umsgpack

import ndo_pin.sim as sim
from ndo_pin.errors import InvalidInputError
from ndo_pin.reproduction import run_case
from ndo_pin.reproduction.pages import ESTIMATED_FORCE, TRUE_FORCE, write_case_pages
from ndo_pin.viz import PALETTE, LegendEntry, Scene, default_color
from ndo_pin.viz.animation import check_times, frame_indices
from ndo_pin.viz.camera import fit_camera, to_meshcat_camera
from ndo_pin.viz.forces import equivalent_tip_force
from ndo_pin.viz.shapes import as_points

# A <script src=...>, <link href=...>, <img src=...> pointing at the network.
_REMOTE = re.compile(r"""<(?:script|link|img|iframe)[^>]*(?:src|href)\s*=\s*["']?(?:https?:)?//""")


def _page_commands(text: str) -> list[dict]:
    """The meshcat commands inlined in a page, decoded."""
    scene = re.search(r"const NDO_SCENE = (\[.*?\]);\n", text, flags=re.S).group(1)
    return [umsgpack.unpackb(base64.b64decode(c)) for c in json.loads(scene)]


@pytest.fixture(scope="module")
def short_case():
    return run_case(sim.RIPPLE, duration=2.0)


def _scene_with_path() -> Scene:
    scene = Scene()
    scene.add_robot("arm3r", "arm", label="the arm")
    scene.add_path("desired", [[1.0, 0.0, 1.0], [1.5, 0.2, 1.2], [2.0, 0.0, 1.0]])
    return scene


# -- validation ---------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("points", "message"),
    [
        (np.zeros((4, 2)), r"expected path 'p' of shape \(N, 3\), got shape \(4, 2\)"),
        (np.zeros((0, 3)), r"of shape \(N, 3\), got shape \(0, 3\)"),
        ([[0.0, np.nan, 0.0]], "expected finite path 'p', got NaN or inf"),
    ],
)
def test_bad_path_points_are_refused_with_their_shape(points, message):
    with pytest.raises(InvalidInputError, match=message):
        Scene().add_path("p", points)


def test_points_with_the_wrong_number_of_rows_are_refused():
    with pytest.raises(InvalidInputError, match=r"one row per time sample \(5\), got 4 rows"):
        as_points(np.zeros((4, 3)), "marker", rows=5)


def test_bad_radius_opacity_and_robot_names_are_refused():
    scene = Scene()
    with pytest.raises(InvalidInputError, match=r"path radius > 0 \[m\], got -0.1"):
        scene.add_path("p", np.zeros((2, 3)), radius=-0.1)
    with pytest.raises(InvalidInputError, match=r"opacity in \(0, 1\], got 1.5"):
        scene.add_robot("arm3r", opacity=1.5)
    scene.add_robot("arm3r", "a")
    with pytest.raises(InvalidInputError, match=r"robot added as one of \['a'\], got 'b'"):
        scene.display(np.zeros(3), "b")


def test_configurations_must_match_the_model_and_the_times():
    scene = Scene()
    scene.add_robot("arm3r", "a")
    with pytest.raises(InvalidInputError, match=r"q for 'a' of shape \(3,\), got \(2,\)"):
        scene.display([0.0, 0.0], "a")
    with pytest.raises(InvalidInputError, match=r"q for 'a' of shape \(4, 3\), got \(5, 3\)"):
        scene.animate(np.arange(4.0), np.zeros((5, 3)))
    with pytest.raises(InvalidInputError, match="expected finite q for 'a'"):
        scene.display([0.0, np.inf, 0.0], "a")
    scene.add_robot("arm3r", "b")
    expected = r"\{robot name: \(N, nq\)\} for robots \['a', 'b'\]"
    with pytest.raises(InvalidInputError, match=expected):
        scene.animate(np.arange(4.0), np.zeros((4, 3)))


def test_times_fps_and_arrow_scale_are_checked():
    with pytest.raises(InvalidInputError, match="finite, non-decreasing times"):
        check_times([0.0, 1.0, 0.5])
    with pytest.raises(InvalidInputError, match=r"expected fps > 0 \[Hz\], got 0.0"):
        frame_indices(np.arange(3.0), 0.0)
    scene = Scene()
    scene.add_robot("arm3r")
    arrows = {"f": (np.zeros((3, 3)), np.ones((3, 3)))}
    with pytest.raises(InvalidInputError, match=r"arrow_scale > 0 \[m per unit\], got -1.0"):
        scene.animate(np.arange(3.0), np.zeros((3, 3)), arrows=arrows, arrow_scale=-1.0)
    with pytest.raises(InvalidInputError, match=r"arrow 'f' as \(origins, vectors\)"):
        scene.animate(np.arange(3.0), np.zeros((3, 3)), arrows={"f": np.ones((3, 3))})


def test_camera_inputs_are_checked():
    with pytest.raises(InvalidInputError, match="non-zero finite camera direction"):
        fit_camera(np.zeros((2, 3)), direction=(0.0, 0.0, 0.0))
    with pytest.raises(InvalidInputError, match=r"camera position of shape \(N, 3\)"):
        Scene().set_camera([1.0, 2.0])


# -- behaviour ------------------------------------------------------------------------------------
def test_frame_indices_pick_the_nearest_samples_and_keep_both_ends():
    t = np.arange(0.0, 1.0005, 0.001)  # 1 kHz for 1 s
    picked = frame_indices(t, 20.0)
    np.testing.assert_array_equal(picked, np.arange(0, 1001, 50))


def test_fitted_camera_sees_the_whole_box():
    points = np.array([[-1.0, -1.0, 0.0], [1.0, 1.0, 2.0]])
    position, target = fit_camera(points, direction=(0.0, -1.0, 0.0))
    np.testing.assert_allclose(target, [0.0, 0.0, 1.0], atol=1e-12)
    # Bounding-sphere radius √3 + 0.15 m pad, at 1.05 × radius / tan(37.5°) in front (−y).
    distance = 1.05 * (np.sqrt(3.0) + 0.15) / np.tan(np.radians(37.5))
    np.testing.assert_allclose(position, [0.0, -distance, 1.0], rtol=1e-12)
    np.testing.assert_allclose(to_meshcat_camera([1.0, 2.0, 3.0]), [1.0, 3.0, -2.0])


def test_legend_lists_robots_paths_and_arrows_in_order_with_their_colours():
    scene = _scene_with_path()
    scene.add_path("with NDO", np.ones((2, 3)))
    scene.add_path("mine", np.ones((2, 3)), color="#123456")
    t = np.arange(3.0)
    arrows = {"true force": (np.zeros((3, 3)), np.ones((3, 3)))}
    scene.animate(t, np.zeros((3, 3)), arrows=arrows)
    assert scene.legend == (
        LegendEntry("the arm", "#3366cc", "robot"),  # the URDF's blue (0.2, 0.4, 0.8)
        LegendEntry("desired", PALETTE["desired"], "path"),
        LegendEntry("with NDO", PALETTE["with NDO"], "path"),
        LegendEntry("mine", "#123456", "path"),
        LegendEntry("true force", PALETTE["true"], "arrow"),
        # |(1, 1, 1)| = 1.73 drawn at most 0.4 m: 0.043 per cm, rounded up to 0.05
        LegendEntry("arrow length: 1 cm per 0.05 N", "", "note"),
    )
    assert default_color("arm without NDO") == PALETTE["without NDO"]
    assert '<div class="note">arrow length: 1 cm per 0.05 N</div>' in scene.static_html()


def test_the_default_arrow_scale_is_one_cm_per_a_round_number():
    from ndo_pin.viz.arrows import arrow_scale_text, round_scale

    for longest, per_cm in ((100.0, 5.0), (40.0, 1.0), (41.0, 2.0), (7.3, 0.2), (0.0, 0.01)):
        scale = round_scale(longest)
        assert 0.01 / scale == pytest.approx(per_cm, rel=1e-12)
        assert longest * scale <= 0.4 + 1e-12
    assert arrow_scale_text(0.002) == "arrow length: 1 cm per 5 N"


def test_page_is_self_contained_and_carries_legend_camera_and_scene():
    scene = _scene_with_path()
    scene.set_camera([3.0, -3.0, 2.0], [1.0, 0.0, 1.0])
    text = scene.static_html(title="A <test> page")
    assert _REMOTE.search(text) is None
    assert "<title>A &lt;test&gt; page</title>" in text
    assert ">desired</div>" in text and "the arm" in text
    assert '"position": [3.0, -3.0, 2.0], "target": [1.0, 0.0, 1.0]' in text
    paths = [c["path"] for c in _page_commands(text) if c["type"] == "set_object"]
    assert "/meshcat/paths/desired" in paths
    assert sum(p.startswith("/meshcat/arm/") for p in paths) == 5  # base, 3 links, tip sphere


def test_example_robot_data_meshes_are_inlined_and_animate():
    scene = Scene()
    robot = scene.add_robot("ur5", "ur5")
    q = np.tile(pin.neutral(robot.model), (3, 1))
    q[:, 1] = [-1.0, -0.5, 0.0]
    assert scene.animate(np.array([0.0, 0.5, 1.0]), q, fps=2.0) == 3
    meshes = [
        c["object"]["object"]
        for c in _page_commands(scene.static_html())
        if c["type"] == "set_object" and c["path"].startswith("/meshcat/ur5/")
    ]
    assert len(meshes) == len(robot.visual_model.geometryObjects) == 7
    for mesh in meshes:  # the Collada text itself, not a path to it
        assert mesh["type"] == "_meshfile_object" and mesh["format"] == "dae"
        assert mesh["data"].lstrip().startswith("<?xml")


def test_remote_reference_pattern_would_catch_a_cdn_script():
    # Guards the guard: the pattern used above does match what it must refuse.
    assert _REMOTE.search('<script src="https://cdn.example.org/three.js"></script>')
    assert _REMOTE.search("<link href='//fonts.example.org/x.css'>")
    assert _REMOTE.search("<script>var a = 'https://example.org';</script>") is None


def test_jupyter_cell_embeds_the_static_page_without_a_server():
    scene = _scene_with_path()
    cell = scene.jupyter_cell(height=300)
    assert cell.data.startswith('<div><iframe srcdoc="&lt;!DOCTYPE html&gt;')
    assert "height:300px" in cell.data
    with pytest.raises(InvalidInputError, match=r"height >= 50 \[px\], got 10"):
        scene.jupyter_cell(height=10)


def test_equivalent_tip_force_recovers_a_force_applied_at_the_tip(arm3r):
    rng = np.random.default_rng(3)
    q = np.column_stack(
        [rng.uniform(-1, 1, 5), rng.uniform(0.2, 1.0, 5), rng.uniform(-1.8, -0.6, 5)]
    )
    forces = rng.normal(0.0, 10.0, (5, 3))  # [N]
    data, tip = arm3r.createData(), arm3r.getFrameId("tip")
    torques = np.array(
        [
            pin.computeFrameJacobian(arm3r, data, qk, tip, pin.LOCAL_WORLD_ALIGNED)[:3].T @ fk
            for qk, fk in zip(q, forces, strict=True)
        ]
    )
    np.testing.assert_allclose(equivalent_tip_force(arm3r, q, torques), forces, atol=1e-9)
    with pytest.raises(InvalidInputError, match="expected a frame of model"):
        equivalent_tip_force(arm3r, q, torques, frame="nose")
    with pytest.raises(InvalidInputError, match=r"torque \(N, 3\), got \(5, 3\) and \(4, 3\)"):
        equivalent_tip_force(arm3r, q, torques[:4])


# -- the reproduce writer -------------------------------------------------------------------
def test_write_case_pages_writes_one_page_per_case(short_case, tmp_path):
    cases = {"ripple": short_case, "again": short_case}
    files = write_case_pages(cases, [], tmp_path / "out")
    assert files == [tmp_path / "out" / "ripple.html", tmp_path / "out" / "again.html"]
    text = files[0].read_text(encoding="utf-8")
    assert 1.0e6 < len(text) < 2.5e6  # 0.85 MB of viewer script + a 2 s case
    assert _REMOTE.search(text) is None
    assert short_case.scenario.title in text
    commands = _page_commands(text)
    objects = {c["path"]: c for c in commands if c["type"] == "set_object"}
    nodes = {"desired": "desired", "with NDO": "with_NDO", "without NDO": "without_NDO"}
    for label, node in nodes.items():
        material = objects[f"/meshcat/paths/{node}"]["object"]["materials"][0]
        assert material["color"] == int(PALETTE[label][1:], 16), label
        assert f">{label}</div>" in text
    for label in (TRUE_FORCE, ESTIMATED_FORCE):
        assert f">{label}</div>" in text
    (animation,) = [c for c in commands if c["type"] == "set_animation"]
    clip = animation["animations"][0]["clip"]
    assert clip["fps"] == 20.0
    assert len(clip["tracks"][0]["keys"]) == 41  # 2 s at 20 key frames per second, both ends


def test_write_case_pages_refuses_names_that_are_not_file_names(short_case, tmp_path):
    with pytest.raises(InvalidInputError, match="usable as a file name, got '../x'"):
        write_case_pages({"../x": short_case}, [], tmp_path)


# -- the floor ------------------------------------------------------------------------------
def test_floor_mesh_is_a_grid_of_flat_quads_at_z_zero():
    from ndo_pin.viz.floor import floor_mesh

    vertices, faces = floor_mesh(half_size=1.0, spacing=0.5, half_width=0.01)
    assert vertices.shape == (4 * 2 * 5, 3) and faces.shape == (2 * 2 * 5, 3)
    np.testing.assert_allclose(vertices[:, 2], -1e-3, atol=0)
    centres = vertices.reshape(-1, 4, 3).mean(axis=1)  # one quad per line
    np.testing.assert_allclose(np.sort(centres[0::2, 1]), [-1.0, -0.5, 0.0, 0.5, 1.0], atol=1e-12)
    np.testing.assert_allclose(np.sort(centres[1::2, 0]), [-1.0, -0.5, 0.0, 0.5, 1.0], atol=1e-12)
    widths = np.ptp(vertices.reshape(-1, 4, 3)[0::2, :, 1], axis=1)
    np.testing.assert_allclose(widths, 0.02, atol=1e-12)
    assert faces.max() == len(vertices) - 1
    with pytest.raises(InvalidInputError, match="half_width < spacing / 2"):
        floor_mesh(spacing=0.5, half_width=0.3)


def test_the_scene_replaces_meshcats_grid_with_the_floor():
    scene = Scene()
    grid = [c for c in scene._window.record.commands() if b"/Grid" in c]
    assert grid and all(b"GridHelper" not in c for c in grid)
    assert any(b"_meshfile_geometry" in c or b"BufferGeometry" in c for c in grid)


def test_locked_visual_fixes_joints_at_neutral_and_names_the_missing_ones():
    from ndo_pin.viz.geometry import load_visual, locked_visual

    full = load_visual("arm3r")
    reduced = locked_visual(full, ["joint2"])
    assert (full.model.nv, reduced.model.nv, reduced.name) == (3, 2, "arm3r")
    assert reduced.visual_model.ngeoms == full.visual_model.ngeoms
    assert locked_visual(full, ["joint2"], name="arm2").name == "arm2"
    # The same tip two ways: the reduced model at (a, c), the full one at (a, 0, c).
    q = np.array([0.4, -0.7])
    tips = []
    for model, qk in ((reduced.model, q), (full.model, np.array([0.4, 0.0, -0.7]))):
        data = model.createData()
        pin.framesForwardKinematics(model, data, qk)
        tips.append(data.oMf[model.getFrameId("tip")].translation.copy())
    np.testing.assert_allclose(tips[0], tips[1], rtol=0.0, atol=1e-12)
    with pytest.raises(InvalidInputError, match=r"joints of 'arm3r' to lock, got \['elbow'\]"):
        locked_visual(full, ["joint1", "elbow"])
