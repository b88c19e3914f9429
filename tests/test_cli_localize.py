"""``estimate --contacts [--localize]`` writes contacts.csv (the columns ``live`` writes) and
prints where each contact was; bad combinations print one line and exit 2 (issue 23).

The log: a Panda held still and pushed at known points of its surface (tests/_pushed.py)."""

from __future__ import annotations

import numpy as np
import pytest
from _pushed import held_log, surface_push

import ndo_pin
from ndo_pin.cli import main
from ndo_pin.residual.contacts_csv import COLUMNS, read_contacts_csv

POSE = np.array([0.0, -0.6, 0.0, -2.2, 0.0, 1.7, 0.8])
LINKS = ("panda_link6", "panda_link7")


@pytest.fixture(scope="module")
def pushed_csv(tmp_path_factory):
    from ndo_pin.contact import contact_surfaces

    model = ndo_pin.load_model("panda_arm")
    surfaces = contact_surfaces(model)
    rng = np.random.default_rng(11)
    pushes = []
    for i, link in enumerate(LINKS):
        candidates = np.flatnonzero(surfaces.link == surfaces.links.index(link))
        pushes.append(surface_push(model, surfaces, POSE, int(rng.choice(candidates)), 18.0,
                                   1.5 + i, 1.9 + i))  # fmt: skip
    log = held_log(model, POSE, pushes, duration=3.8, seed=2)
    path = tmp_path_factory.mktemp("pushed") / "pushed.csv"
    log.write_csv(path)
    return path, pushes


def _estimate(path, out, *extra):
    return main(["estimate", str(path), "--robot", "panda_arm", "--out", str(out), "--no-page",
                 *extra])  # fmt: skip


def test_localize_writes_the_link_point_and_force_of_each_contact(pushed_csv, tmp_path, capsys):
    path, pushes = pushed_csv
    assert _estimate(path, tmp_path / "out", "--contacts", "--localize") == 0
    printed = capsys.readouterr().out
    rows = read_contacts_csv(tmp_path / "out" / "contacts.csv")
    assert [r.link for r in rows] == [p.link for p in pushes]
    for row, push in zip(rows, pushes, strict=True):
        assert np.linalg.norm(row.point - push.point) < 0.01
        assert abs(np.linalg.norm(row.force) / np.linalg.norm(push.force) - 1.0) < 0.05
        x, y, z = row.point
        assert f"    on {push.link} at ({x:.3f}, {y:.3f}, {z:.3f}) m, " in printed
    assert "2 contact event(s)" in printed
    assert {"contacts.csv", "contacts.png"} <= {p.name for p in (tmp_path / "out").iterdir()}
    assert "momentum observer, K = 20, " in printed  # the gain --localize takes (gains.py)


@pytest.mark.parametrize(
    ("extra", "said"),
    [
        (["--contacts"], "momentum observer, K = 45, "),  # the detector's default
        (["--contacts", "--localize", "--gain", "30"], "momentum observer, K = 30, "),
        (["--contacts", "--localize", "--observer", "ndo"], "NDO, c = 50, "),
    ],
)
def test_localize_runs_the_momentum_observer_at_20_unless_told(pushed_csv, tmp_path, capsys,
                                                               extra, said):  # fmt: skip
    path, _ = pushed_csv
    assert _estimate(path, tmp_path / "out", *extra) == 0
    assert said in capsys.readouterr().out


def test_the_default_gains_of_estimate_and_live():
    from ndo_pin.cli.gains import LOCALIZING, OBSERVERS, default_gain

    assert default_gain("momentum", None, localize=False) == OBSERVERS["momentum"] == 45.0
    assert default_gain("momentum", None, localize=True) == LOCALIZING == 20.0
    assert default_gain("momentum", 70.0, localize=True) == 70.0
    assert default_gain("fdo", None, localize=True) == OBSERVERS["fdo"]


def test_contacts_alone_write_the_same_columns_unlocalized(pushed_csv, tmp_path, capsys):
    path, pushes = pushed_csv
    assert _estimate(path, tmp_path / "out", "--contacts") == 0
    assert " on panda_link" not in capsys.readouterr().out
    text = (tmp_path / "out" / "contacts.csv").read_text(encoding="utf-8").splitlines()
    assert text[0] == ",".join(COLUMNS) and len(text) == 1 + len(pushes)
    rows = read_contacts_csv(tmp_path / "out" / "contacts.csv")
    assert all(r.link is None and np.all(np.isnan(r.force)) for r in rows)


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--localize"], "--localize: needs --contacts (it localizes the contact events)"),
        (["--contacts", "--localize", "--robot", "arm3r"], "expected collision geometry"),
    ],
)
def test_bad_localize_input_prints_one_line(pushed_csv, tmp_path, capsys, argv, message):
    path, _ = pushed_csv
    robot = ["--robot", "panda_arm"] if "--robot" not in argv else []
    if "arm3r" in argv:  # a 3-joint arm's log
        import ndo_pin.sim as sim
        from ndo_pin.logs import record

        path = tmp_path / "arm.csv"
        record(sim.simulate(sim.FRICTION_PAYLOAD, duration=1.5), ndo_pin.load_model("arm3r"),
               rate=500.0).write_csv(path)  # fmt: skip
    status = main(["estimate", str(path), *robot, "--out", str(tmp_path / "o"), "--no-page",
                   *argv])  # fmt: skip
    err = capsys.readouterr().err.strip()
    assert status == 2
    assert len(err.splitlines()) == 1 and message in err, err
    assert not (tmp_path / "o").exists()


def test_live_localize_needs_a_hold(capsys):
    status = main(["live", "--sim", "--motion", "excite", "--localize", "--out", "x"])
    err = capsys.readouterr().err.strip()
    assert status == 2
    assert err.endswith(
        "live: error: --localize: needs --motion hold (it localizes the detector's contacts)"
    )


def test_the_page_draws_a_urdf_whose_meshes_resolve_beside_it(tmp_path):
    from argparse import Namespace

    from ndo_pin.cli.estimate import _drawn

    franky_sim = pytest.importorskip("franky_sim", reason="its FR3 URDF has meshes beside it")
    from pathlib import Path

    meshed = Path(franky_sim.__file__).parent / "assets" / "fr3.urdf"
    model = ndo_pin.load_model("panda_arm")
    assert _drawn(Namespace(robot=str(meshed), package_dir=None), model) == str(meshed)
    broken = tmp_path / "fr3.urdf"  # the same URDF away from its meshes
    broken.write_text(meshed.read_text(encoding="utf-8"), encoding="utf-8")
    assert _drawn(Namespace(robot=str(broken), package_dir=None), model) is model
    assert _drawn(Namespace(robot="panda_arm", package_dir=None), model) == "panda_arm"
