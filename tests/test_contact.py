"""ndo_pin.contact on exact residuals: the cone solve against scipy's NNLS, the surfaces'
normals against the meshes, and localize / localize_event / ContactTracker on residuals
J_pᵀF of known pushes (the Panda; noise of a real Panda's momentum residual)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from scipy.optimize import nnls

import ndo_pin
from ndo_pin.contact import (
    ContactSurfaces,
    ContactTracker,
    EventLocalization,
    Localization,
    contact_surfaces,
    kernel,
    localize,
    localize_event,
)
from ndo_pin.contact.cone import cone_edges, solve_cone
from ndo_pin.errors import InvalidInputError, ModelError

SIGMA = np.array([0.08, 0.08, 0.06, 0.04, 0.004, 0.008, 0.013])  # [N·m] a real Panda's
Q = np.array([0.0, -0.4, 0.0, -2.0, 0.0, 1.8, 0.8])


@pytest.fixture(scope="module")
def panda():
    return ndo_pin.load_model("panda_arm")


@pytest.fixture(scope="module")
def surfaces(panda):
    return contact_surfaces(panda)


def _problems(rng, k, nv=7, rank=3):
    normal = rng.normal(size=(k, 3))
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    G = cone_edges(normal, 0.5)
    A = rng.normal(size=(k, nv, 3))
    A[:, :, rank:] = 0.0  # rank-deficient J_pᵀ (a link near the base) when rank < 3
    lam = rng.uniform(0, 1, (k, 8)) * (rng.uniform(size=(k, 8)) < 0.4)
    r = np.einsum("kji,kmi,km->kj", A, G, lam) + 0.05 * rng.normal(size=(k, nv))
    r[: k // 3] = rng.normal(size=(k // 3, nv))  # and residuals no push explains
    return A, r, G


@pytest.mark.parametrize("rank", [3, 2, 1])
def test_the_cone_solve_is_scipys_nnls(rank):
    rng = np.random.default_rng(rank)
    A, r, G = _problems(rng, 300, rank=rank)
    H, b, c = np.einsum("kji,kjl->kil", A, A), np.einsum("kji,kj->ki", A, r), (r * r).sum(1)
    chi2, F = solve_cone(H, b, c, G)
    for i in range(len(A)):
        lam, norm = nnls(A[i] @ G[i].T, r[i])
        np.testing.assert_allclose(chi2[i], norm**2, rtol=1e-9, atol=1e-10)
        if rank == 3:
            np.testing.assert_allclose(F[i], G[i].T @ lam, atol=1e-8)


def test_the_compiled_fit_is_the_array_one():
    """fit_points (H and b from the joint blocks and [p]×) against H = J_p W² J_pᵀ formed
    directly and solve_cone."""
    rng = np.random.default_rng(5)
    nv, k = 7, 200
    J = rng.normal(size=(1, 3, 6, nv))  # three joints
    w, r = rng.uniform(1, 20, nv), rng.normal(size=(1, nv))
    Jw = J * w
    blocks = kernel.blocks(Jw, r * w)
    joint = rng.integers(0, 3, k)
    point = rng.normal(scale=0.1, size=(k, 3))
    normal = rng.normal(size=(k, 3))
    G = cone_edges(normal / np.linalg.norm(normal, axis=1, keepdims=True), 0.5)
    chi2, F = kernel.fit(blocks, joint, point, G, np.arange(k))
    pairs = zip(joint, point, strict=True)
    Jp = np.array([Jw[0, j, :3] - pin.skew(p) @ Jw[0, j, 3:] for j, p in pairs])
    H, b = np.einsum("kiv,kjv->kij", Jp, Jp), np.einsum("kiv,v->ki", Jp, r[0] * w)
    chi2_direct, F_direct = solve_cone(H, b, np.sum((r * w) ** 2), G)
    np.testing.assert_allclose(chi2[0], chi2_direct, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(F[0], F_direct, atol=1e-8)


def test_the_surfaces_are_the_collision_meshes_with_outward_normals(panda, surfaces):
    import trimesh

    assert isinstance(surfaces, ContactSurfaces)
    assert contact_surfaces(panda) is surfaces  # cached per model
    assert surfaces.links[0] == "panda_link1" and "panda_hand" in surfaces.links
    assert surfaces.point.shape == surfaces.normal.shape == (len(surfaces), 3)
    np.testing.assert_allclose(np.linalg.norm(surfaces.normal, axis=1), 1.0, atol=1e-12)
    # link 4's points, back in its frame, lie on its mesh, and 2 mm out along the normal
    # is outside it, 2 mm in is inside
    frame = panda.frames[panda.getFrameId("panda_link4")]
    rows = surfaces.link == surfaces.links.index("panda_link4")
    R, o = frame.placement.rotation, frame.placement.translation
    p = (surfaces.point[rows] - o) @ R
    n = surfaces.normal[rows] @ R
    mesh = trimesh.load(surfaces.package_dirs[0] + "/example-robot-data/robots/"
                        "panda_description/meshes/collision/link4.stl", force="mesh")  # fmt: skip
    assert len(p) > 500
    _, distance, _ = trimesh.proximity.closest_point(mesh, p[:200])
    assert distance.max() < 1e-9
    assert not mesh.contains(p[:200] + 0.002 * n[:200]).any()
    assert mesh.contains(p[:200] - 0.002 * n[:200]).mean() > 0.95  # thin walls aside
    # about one point per spacing² of area (the buried ones near the joints dropped)
    assert 0.4 < rows.sum() * 0.01**2 / mesh.area < 1.2


def _push(model, surfaces, k, q, magnitude, rng):
    """Residual J_pᵀF (nv,) of a push at candidate k, F in its cone; (world point, force)."""
    data = model.createData()
    pin.computeJointJacobians(model, data, q)
    j = int(surfaces.joint[k])
    J = pin.getJointJacobian(model, data, j, pin.LOCAL)
    p = surfaces.point[k]
    G = cone_edges(surfaces.normal[k][None], 0.5)[0]
    F = G.T @ rng.dirichlet(np.ones(8))
    F *= magnitude / np.linalg.norm(F)
    pose = data.oMi[j]
    return (J[:3] - pin.skew(p) @ J[3:]).T @ F, pose.act(p), pose.rotation @ F


@pytest.fixture(scope="module")
def truth(panda):
    """Points to push: the same meshes sampled apart from the candidates."""
    return contact_surfaces(panda, spacing=0.0043)


@pytest.mark.parametrize("link", ["panda_link6", "panda_hand"])
def test_localize_finds_a_push_on_a_distal_link(panda, surfaces, truth, link):
    from _reach import posed_mesh, reachable

    from ndo_pin.contact.source import urdf_source

    rng = np.random.default_rng(7)
    rows = np.flatnonzero(truth.link == truth.links.index(link))
    mesh = posed_mesh(panda, Q, urdf_source("panda_arm"))
    errors = []
    for k in rng.choice(rows, 10, replace=False):
        r, point, force = _push(panda, truth, k, Q, 20.0, rng)
        if not reachable(mesh, point, force):
            continue  # a pusher would stand inside the arm (1 of the 10 on the hand)
        found = localize(panda, Q, r + rng.normal(size=7) * SIGMA, sigma=SIGMA, surfaces=surfaces)
        assert isinstance(found, Localization) and found.observable
        assert found.link == link
        errors.append(np.linalg.norm(found.point - point))
        np.testing.assert_allclose(found.force, force, atol=0.1 * 20.0)
        assert np.min(np.linalg.norm(found.consistent - point, axis=1)) < 0.01
        assert found.consistent_links[0] == link
        local = panda.frames[panda.getFrameId(link)].placement
        data = panda.createData()
        pin.framesForwardKinematics(panda, data, Q)
        np.testing.assert_allclose(data.oMf[panda.getFrameId(link)].act(found.point_local),
                                   found.point, atol=1e-12)  # fmt: skip
        assert local is not None
    assert len(errors) >= 9 and np.median(errors) < 0.006


def test_a_push_near_the_base_is_not_given_a_point(panda, surfaces, truth):
    rng = np.random.default_rng(3)
    rows = np.flatnonzero(truth.link == truth.links.index("panda_link1"))
    said = 0
    for k in rng.choice(rows, 10, replace=False):
        r, _, _ = _push(panda, truth, k, Q, 20.0, rng)
        found = localize(panda, Q, r + rng.normal(size=7) * SIGMA, sigma=SIGMA, surfaces=surfaces)
        if not found.observable:
            assert found.link is None and np.isnan(found.point).all()
            said += found.consistent_links[0] in ("panda_link1", "panda_link2")
    assert said >= 7  # 9 of 10 measured


def test_an_event_and_the_tracker_follow_one_push(panda, surfaces, truth):
    rng = np.random.default_rng(11)
    k = int(np.flatnonzero(truth.link == truth.links.index("panda_link5"))[123])
    r, point, force = _push(panda, truth, k, Q, 1.0, rng)
    N = 200
    profile = 20.0 * np.sin(np.linspace(0.05, np.pi - 0.05, N)) ** 2
    residual = profile[:, None] * r + rng.normal(size=(N, 7)) * SIGMA
    q = np.tile(Q, (N, 1))
    t = 0.001 * np.arange(N)
    event = localize_event(panda, q, residual, sigma=SIGMA, surfaces=surfaces, t=t)
    assert isinstance(event, EventLocalization)
    assert event.link == "panda_link5"
    assert np.linalg.norm(event.point - point) < 0.02
    peak = event.peak_index
    assert abs(peak - N // 2) < N // 4
    np.testing.assert_allclose(event.force, profile[peak] * force, atol=0.1 * profile[peak])
    assert event.peak_force == pytest.approx(np.linalg.norm(event.force))
    np.testing.assert_array_equal(event.samples.t, t)
    assert event.samples.force.shape == (N, 3) and event.samples.point.shape == (N, 3)
    mid = N // 2
    np.testing.assert_allclose(event.samples.force[mid], profile[mid] * force,
                               atol=0.1 * profile[mid])  # fmt: skip
    tracker = ContactTracker(panda, surfaces=surfaces, sigma=SIGMA, particles=200)
    first = tracker.start(q[10], residual[10])
    assert isinstance(first, Localization)
    for i in range(11, N - 10):
        found = tracker.update(q[i], residual[i])
    assert found.link == "panda_link5"
    assert np.linalg.norm(found.point - point) < 0.03
    summary = tracker.summary()
    assert summary.link == "panda_link5" and len(summary.samples.t) == N - 20
    tracker.start(q[10], residual[10])  # a new event on the same tracker
    assert len(tracker.summary().samples.t) == 1


def test_an_event_longer_than_the_tracker_s_history_keeps_every_sample(
    panda, surfaces, truth, monkeypatch
):
    """The tracker keeps an event's samples in one array, grown when full: a summary over
    more samples than it first held gives the same track as a tracker that never grew."""
    from ndo_pin.contact import tracker as module

    rng = np.random.default_rng(4)
    k = int(np.flatnonzero(truth.link == truth.links.index("panda_link6"))[7])
    r, _, _ = _push(panda, truth, k, Q, 1.0, rng)
    N = 40
    residual = 15.0 * np.sin(np.linspace(0.1, np.pi - 0.1, N))[:, None] ** 2 * r
    residual += rng.normal(size=(N, 7)) * SIGMA
    t = 0.5 + 0.001 * np.arange(N)
    summaries = []
    for history in (8, N):  # 8: the array grows twice (16, 32, 64)
        monkeypatch.setattr(module, "HISTORY", history)
        tracker = ContactTracker(panda, surfaces=surfaces, sigma=SIGMA, seed=1)
        tracker.start(Q, residual[0], t[0])
        for i in range(1, N):
            tracker.update(Q, residual[i], t[i])
        summaries.append(tracker.summary())
    small, large = summaries
    np.testing.assert_array_equal(small.samples.t, t)
    np.testing.assert_array_equal(small.samples.force, large.samples.force)
    assert small.link == large.link and small.peak_index == large.peak_index


def test_each_tracker_estimate_is_its_own_fit_through_the_sweeps(panda, surfaces, truth):
    """Once the first sweep is over, every sample's estimate is on the pushed link (the
    samples that reseed the particles after a later sweep included: an earlier tracker
    reported no link at those), and its misfit is that of its point and force on that
    sample, computed apart: χ² = ‖w∘(r − J_pᵀF)‖² + ‖F‖²/F₀², J_p the point's Jacobian."""
    from ndo_pin.contact import fit
    from ndo_pin.contact.tracker import SWEEP

    first_sweep = np.ceil(len(surfaces) / SWEEP) + 1
    rng = np.random.default_rng(5)
    k = int(np.flatnonzero(truth.link == truth.links.index("panda_link6"))[40])
    r, _, _ = _push(panda, truth, k, Q, 1.0, rng)
    N = 120  # rising from 1 % to the peak over 60 samples: the residual doubles six times
    residual = 15.0 * np.sin(np.linspace(0.1, np.pi - 0.1, N))[:, None] ** 2 * r
    residual += rng.normal(size=(N, 7)) * SIGMA
    tracker = ContactTracker(panda, surfaces=surfaces, sigma=SIGMA)
    data = panda.createData()
    for i in range(N):
        found = tracker.start(Q, residual[i]) if i == 0 else tracker.update(Q, residual[i])
        if i > first_sweep:
            assert found.link == "panda_link6", i  # once the first sweep has seen the arm
        if found.link is None:
            continue
        joint = panda.frames[panda.getFrameId(found.link)].parentJoint
        pin.computeJointJacobians(panda, data, Q)
        J = pin.getJointJacobian(panda, data, joint, pin.LOCAL_WORLD_ALIGNED)
        Jp = J[:3] - pin.skew(found.point - data.oMi[joint].translation) @ J[3:]
        chi2 = np.sum(((residual[i] - Jp.T @ found.force) / SIGMA) ** 2)
        chi2 += np.sum(found.force**2) / fit.FORCE_SCALE**2
        np.testing.assert_allclose(found.misfit**2, chi2, rtol=1e-6, atol=1e-9)


def test_the_ranks_at_an_onset_are_each_joint_s_rank(panda, surfaces):
    """``Prepared.ranks`` (one batched SVD, at a tracker's start) gives every joint the rank
    ``Prepared.rank`` gives it alone, at random poses and at a singular one (the Panda
    stretched out, q = 0: joints 1, 3, 5 and 7 aligned)."""
    from ndo_pin.contact.localize import setup

    _, prep, w = setup(panda, surfaces, SIGMA, 0.5)
    rng = np.random.default_rng(2)
    low, high = panda.lowerPositionLimit, panda.upperPositionLimit
    poses = [*(rng.uniform(low, high) for _ in range(10)), np.zeros(panda.nq)]
    for q in poses:
        ranks = prep.ranks(q, w)
        assert sorted(ranks) == sorted(int(j) for j in prep.joints)
        assert ranks == {j: prep.rank(q, j, w) for j in ranks}
    assert prep.ranks(np.zeros(panda.nq), w)[3] < prep.ranks(poses[0], w)[3]  # aligned axes


def test_set_sigma_is_a_tracker_made_with_that_sigma(panda, surfaces, truth):
    """A tracker given σ later (the live detector's quiet window) estimates as one made with
    it, sample for sample; a bad σ is refused with its message."""
    rng = np.random.default_rng(9)
    k = int(np.flatnonzero(truth.link == truth.links.index("panda_link7"))[17])
    r, _, _ = _push(panda, truth, k, Q, 12.0, rng)
    residual = r + rng.normal(size=(40, 7)) * SIGMA
    made = ContactTracker(panda, surfaces=surfaces, sigma=SIGMA, seed=3)
    later = ContactTracker(panda, surfaces=surfaces, seed=3)
    later.set_sigma(SIGMA)
    runs = []
    for tracker in (made, later):
        runs.append([tracker.start(Q, residual[0])])
        runs[-1] += [tracker.update(Q, row) for row in residual[1:]]
    for a, b in zip(*runs, strict=True):
        assert a.link == b.link
        np.testing.assert_allclose(b.point, a.point, rtol=0, atol=1e-12)
        np.testing.assert_allclose(b.misfit, a.misfit, rtol=1e-12)
    with pytest.raises(InvalidInputError, match="sigma > 0"):
        later.set_sigma([1, 1, 1, 0, 1, 1, 1])


def test_bad_inputs_say_what_was_expected(panda, surfaces):
    with pytest.raises(InvalidInputError, match=r"expected q \(7,\) and residual \(7,\)"):
        localize(panda, np.zeros(6), np.zeros(7), surfaces=surfaces)
    with pytest.raises(InvalidInputError, match="finite residual, got nan at sample 0, element 3"):
        localize(panda, Q, [0, 0, 0, np.nan, 0, 0, 0], surfaces=surfaces)
    with pytest.raises(InvalidInputError, match="sigma > 0"):
        localize(panda, Q, np.zeros(7), sigma=[1, 1, 1, 0, 1, 1, 1], surfaces=surfaces)
    with pytest.raises(InvalidInputError, match="spacing in"):
        contact_surfaces(panda, spacing=0.5)
    with pytest.raises(InvalidInputError, match="particles as an integer >= 20"):
        ContactTracker(panda, surfaces=surfaces, particles=5)
    with pytest.raises(InvalidInputError, match="start"):
        ContactTracker(panda, surfaces=surfaces).update(Q, np.zeros(7))
    anonymous = pin.Model(panda)
    anonymous.name = "my_arm"
    with pytest.raises(ModelError, match="expected urdf= for a model named 'my_arm'"):
        contact_surfaces(anonymous)


def test_the_depth_penalty_keeps_pushes_near_the_base_near_the_base(panda, surfaces, truth,
                                                                    monkeypatch):  # fmt: skip
    """Without the penalty a push on links 1-2 is blamed on a distal link (it fits the noise
    better for its freedom alone); with 2 per joint it is named (consistent_links[0]) as
    link 1 or 2 in most: 20 pushes, 1 of 20 named without, 18 of 20 with (measured)."""
    from ndo_pin.contact import fit

    rng = np.random.default_rng(21)
    base = np.flatnonzero(truth.joint <= 2)
    pushes = [_push(panda, truth, k, Q, 20.0, rng) for k in rng.choice(base, 20, replace=False)]
    noise = rng.normal(size=(20, 7)) * SIGMA
    named = {}
    for penalty in (0.0, fit.DEPTH_PENALTY):
        monkeypatch.setattr(fit, "DEPTH_PENALTY", penalty)
        fresh = surfaces.subset(np.arange(len(surfaces)))  # a new object: a new Prepared
        links = [localize(panda, Q, r + n, sigma=SIGMA, surfaces=fresh).consistent_links[0]
                 for (r, _, _), n in zip(pushes, noise, strict=True)]  # fmt: skip
        named[penalty] = sum(link in ("panda_link1", "panda_link2") for link in links)
    print(named)
    assert named[0.0] <= 5 and named[fit.DEPTH_PENALTY] >= 15


_URDF = """<robot name="two_link">
  <link name="base"/>
  <link name="upper">
    <inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <collision><origin xyz="0 0 0.15"/><geometry><cylinder radius="0.04" length="0.3"/></geometry>
    </collision>
  </link>
  <link name="lower">
    <inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <collision><origin xyz="0 0 0.1"/><geometry><box size="0.05 0.05 0.2"/></geometry></collision>
    <collision><origin xyz="0 0 0.22"/><geometry><sphere radius="0.03"/></geometry></collision>
    COLLISION
  </link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="upper"/>
    <axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="upper"/><child link="lower"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="10" velocity="1"/>
  </joint>
</robot>"""


def test_primitives_are_sampled_and_a_missing_mesh_is_named(tmp_path):
    path = tmp_path / "two_link.urdf"
    path.write_text(_URDF.replace("COLLISION", ""))
    model = ndo_pin.load_model(str(path))
    surfaces = contact_surfaces(model, urdf=path, spacing=0.01)
    assert surfaces.links == ("upper", "lower")
    upper = surfaces.point[surfaces.link == 0]
    # the cylinder's side: radius 4 cm about the joint's z, from 0 to 0.3 m
    radius = np.hypot(upper[:, 0], upper[:, 1])
    side = (upper[:, 2] > 0.005) & (upper[:, 2] < 0.295)
    np.testing.assert_allclose(radius[side], 0.04, rtol=0.02)  # a 48-sided prism
    lower = surfaces.point[surfaces.link == 1]
    assert lower[:, 2].max() == pytest.approx(0.25, abs=0.002)  # the sphere's top
    # a push on the box's face is found on it (2 joints: the base joint sees it in 1 or 2
    # directions, so only the rank rule decides what is said)
    found = localize(model, np.zeros(2), [-3.0, -1.0], sigma=0.01, surfaces=surfaces)
    assert found.consistent_links and not found.observable  # rank 2 < 3
    broken = tmp_path / "broken.urdf"
    mesh = (
        '<collision><geometry><mesh filename="package://nowhere/lower.stl"/></geometry></collision>'
    )
    broken.write_text(_URDF.replace("COLLISION", mesh))
    with pytest.raises(
        ndo_pin.errors.UrdfError, match=r"'package://nowhere/lower.stl' of link 'lower'"
    ):
        contact_surfaces(ndo_pin.load_model(str(broken)), urdf=broken)


def test_the_noise_floor_is_a_fifth_of_the_largest_joint_s():
    """``residual_sigma``: each joint's standard deviation, at least RELATIVE_FLOOR of the
    largest and SIGMA_FLOOR: the weights w = 1/σ keep their ratios when every joint's noise
    scales together (a faster observer), which an absolute floor does not."""
    from ndo_pin.contact import residual_sigma
    from ndo_pin.contact.results import RELATIVE_FLOOR, SIGMA_FLOOR

    rng = np.random.default_rng(8)
    spread = np.array([0.07, 0.08, 0.05, 0.04, 0.004, 0.005, 0.012])
    x = rng.normal(size=(20000, 7))
    x = (x - x.mean(axis=0)) / x.std(axis=0) * spread  # exactly these deviations
    sigma = residual_sigma(x)
    np.testing.assert_allclose(sigma, np.maximum(spread, RELATIVE_FLOOR * 0.08), rtol=1e-12)
    np.testing.assert_allclose(sigma[4:6], 0.016, rtol=1e-12)  # the wrist: a fifth of 0.08
    np.testing.assert_allclose(residual_sigma(0.5 * x), 0.5 * sigma, rtol=1e-12)  # same weights
    np.testing.assert_allclose(residual_sigma(np.zeros((5, 7))), SIGMA_FLOOR, rtol=0)
    np.testing.assert_allclose(residual_sigma(x, relative=0.0), np.maximum(spread, SIGMA_FLOOR),
                               rtol=1e-12)  # fmt: skip
