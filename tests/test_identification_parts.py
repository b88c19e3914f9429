"""The identification's parts: regressor identities, pseudo-inertia, filter, excitation."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from _robots import VELOCITY_SCALE, panda, true_panda

import ndo_pin
from ndo_pin.identification.consistency import pseudo_inertia
from ndo_pin.identification.excitation import excitation
from ndo_pin.identification.filtering import filter_motion
from ndo_pin.identification.normal import NormalEquations
from ndo_pin.identification.regressor import Terms, inertial_parameters, parse_friction, regressor


def _samples(model, count, seed=0):
    rng = np.random.default_rng(seed)
    q = np.array([pin.randomConfiguration(model) for _ in range(count)])
    return q, rng.normal(size=(count, model.nv)), rng.normal(size=(count, model.nv))


def test_regressor_times_parameters_is_rnea_with_armature_and_friction():
    true, friction = true_panda()
    q, dq, ddq = _samples(true, 20)
    terms = Terms(velocity_scale=VELOCITY_SCALE)
    W, known = regressor(true, true.createData(), terms, q, dq, ddq)
    theta = np.concatenate(
        [
            inertial_parameters(true),
            true.armature,
            friction.viscous,
            friction.coulomb,
            friction.offset,
        ]
    )
    data = true.createData()
    expected = np.array([pin.rnea(true, data, *s) for s in zip(q, dq, ddq, strict=True)])
    expected += friction.torque(dq)
    np.testing.assert_allclose(known, 0.0, atol=0.0)
    np.testing.assert_allclose(W @ theta, expected.ravel(), rtol=0.0, atol=1e-10)


def test_known_terms_carry_what_is_not_identified():
    true, _ = true_panda()
    q, dq, ddq = _samples(true, 5, seed=1)
    W, known = regressor(true, true.createData(), Terms(False, False, ()), q, dq, ddq)
    data = true.createData()
    expected = np.array([pin.rnea(true, data, *s) for s in zip(q, dq, ddq, strict=True)])
    assert W.shape == (5 * 7, 0)
    np.testing.assert_allclose(known, expected.ravel(), rtol=0.0, atol=1e-10)


def test_dynamic_parameter_order_is_about_the_joint_origin():
    body = pin.Inertia(2.0, np.array([0.1, -0.2, 0.3]), np.diag([0.01, 0.02, 0.03]))
    m, c = body.mass, body.lever
    about_origin = body.inertia + m * (c @ c * np.eye(3) - np.outer(c, c))
    expected = [m, *(m * c)] + [
        about_origin[i, j] for i, j in [(0, 0), (0, 1), (1, 1), (0, 2), (1, 2), (2, 2)]
    ]
    np.testing.assert_allclose(body.toDynamicParameters(), expected, rtol=1e-14)


def test_pseudo_inertia_of_a_point_mass_and_a_box():
    point = pin.Inertia(1.5, np.array([0.1, 0.2, -0.3]), np.zeros((3, 3)))
    column = np.append(point.lever, 1.0)
    np.testing.assert_allclose(
        pseudo_inertia(point.toDynamicParameters()), 1.5 * np.outer(column, column), atol=1e-14
    )
    # a solid box a x b x c at the origin: J = diag(m a²/12, m b²/12, m c²/12, m)
    m, a, b, c = 2.0, 0.3, 0.2, 0.1
    box = pin.Inertia(
        m, np.zeros(3), np.diag([b * b + c * c, a * a + c * c, a * a + b * b]) * m / 12
    )
    np.testing.assert_allclose(
        pseudo_inertia(box.toDynamicParameters()),
        np.diag([m * a * a / 12, m * b * b / 12, m * c * c / 12, m]),
        atol=1e-14,
    )
    # the triangle inequality violated (I_zz > I_xx + I_yy): not a real body, J not PSD
    impossible = pin.Inertia(1.0, np.zeros(3), np.diag([0.01, 0.01, 0.03]))
    assert np.linalg.eigvalsh(pseudo_inertia(impossible.toDynamicParameters())).min() < 0


def test_filtered_acceleration_of_a_noisy_sine():
    rng = np.random.default_rng(3)
    t = np.arange(5000) * 1e-3
    w = 2 * np.pi * 1.5
    dq = np.sin(w * t)[:, None] + 2e-3 * rng.standard_normal((5000, 1))
    motion = filter_motion(t, np.zeros((5000, 1)), dq, cutoff=10.0)
    # 1.5 Hz is well inside the 10 Hz pass band: |H|² = 1/(1 + (1.5/10)^8) ≈ 1 − 3e-7
    np.testing.assert_allclose(motion.ddq[:, 0], w * np.cos(w * motion.t), atol=0.02 * w)
    assert motion.t[0] >= 0.2 and motion.t[-1] <= t[-1] - 0.2


def test_filter_refuses_a_cutoff_above_nyquist():
    t = np.arange(100) * 0.01
    with pytest.raises(ndo_pin.InvalidInputError, match=r"cut-off in \(0, 50\) Hz .* got 60.0"):
        filter_motion(t, np.zeros((100, 1)), np.zeros((100, 1)), cutoff=60.0)


def test_parse_friction_names_the_terms():
    assert parse_friction("offset_coulomb_viscous") == ("viscous", "coulomb", "offset")
    assert parse_friction(None) == ()
    with pytest.raises(ndo_pin.InvalidInputError, match="'stiction_viscous'"):
        parse_friction("stiction_viscous")


def test_excitation_rank_matches_the_svd_and_finds_the_base_body():
    model = panda()
    q, dq, ddq = _samples(model, 200, seed=4)
    terms = Terms(velocity_scale=VELOCITY_SCALE)
    W, _ = regressor(model, model.createData(), terms, q, dq, ddq)
    scale = np.ones(W.shape[1])
    equations = NormalEquations(model.nv, scale)
    equations.add(W, np.zeros(len(W)))
    R, _ = equations.factor()
    found = excitation(R, scale, equations.rows, 0.0)
    assert found.rank == np.linalg.matrix_rank(W)
    names = terms.names(model)
    unexcited = {names[i] for i in found.unexcited}
    # body 1 turns about a fixed vertical axis: only I_zz (with the armature) moves a torque
    assert {"panda_joint1.m", "panda_joint1.mcx", "panda_joint1.Ixx"} <= unexcited
    assert "viscous.panda_joint3" not in unexcited


def test_normal_equations_rms_matches_the_direct_residual():
    rng = np.random.default_rng(5)
    W, y, theta = rng.normal(size=(300, 4)), rng.normal(size=300), rng.normal(size=4)
    equations = NormalEquations(3, np.array([1.0, 0.1, 2.0, 5.0]))
    equations.add(W[:150], y[:150])
    equations.add(W[150:], y[150:])
    direct = np.sqrt(np.mean((W @ theta - y).reshape(-1, 3) ** 2, axis=0))
    np.testing.assert_allclose(equations.rms(theta), direct, rtol=1e-10)
    R, z = equations.factor()
    np.testing.assert_allclose(R.T @ R, W.T @ W, rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(R.T @ z, W.T @ y, rtol=1e-10, atol=1e-10)


def test_rows_without_logged_velocities_follow_the_positions():
    from ndo_pin.identification.parallel import filtered_rows

    model = panda()
    t = np.arange(3000) * 1e-3
    w = 2 * np.pi * np.arange(1, 8) * 0.15
    q = 0.3 * np.sin(w * t[:, None]) + np.array([0, -0.3, 0, -1.9, 0, 1.7, 0.8])
    dq = 0.3 * w * np.cos(w * t[:, None])
    tau = np.zeros_like(q)
    terms = Terms(friction=("viscous",))
    data = model.createData()
    rows = [
        filtered_rows(model, data, terms, t, q, v, tau, edge=e) for v, e in ((dq, 0.4), (None, 0.2))
    ]
    logged, derived = (np.vstack([W for W, _ in chunks]) for chunks in rows)
    # central differences of filtered 0.15-1 Hz sines: O((ω dt)²) from the logged velocity;
    # without it twice the edge is dropped (the positions' filter has its own start-up)
    assert derived.shape == logged.shape
    np.testing.assert_allclose(derived, logged, atol=1e-3 * np.abs(logged).max())


def test_chunked_rows_match_one_chunk(monkeypatch):
    """Chunks with a 4/cutoff margin give the rows of one long chunk, up to what the filter's
    impulse response and its edge padding leave after the margin (measured: 3e-6 of the
    largest entry of W, 1e-5 of the largest unfiltered torque, white here)."""
    from ndo_pin.identification import parallel

    model = panda()
    t = np.arange(3000) * 1e-3
    w = 2 * np.pi * np.arange(1, 8) * 0.15
    q = 0.3 * np.sin(w * t[:, None]) + np.array([0, -0.3, 0, -1.9, 0, 1.7, 0.8])
    dq = 0.3 * w * np.cos(w * t[:, None])
    tau = np.random.default_rng(6).normal(size=q.shape)
    terms, data = Terms(velocity_scale=VELOCITY_SCALE), model.createData()

    def rows():
        chunks = list(parallel.filtered_rows(model, data, terms, t, q, dq, tau))
        return np.vstack([W for W, _ in chunks]), np.concatenate([y for _, y in chunks]), chunks

    W_one, y_one, chunks = rows()
    assert len(chunks) == 1
    monkeypatch.setattr(parallel, "_CHUNK", 700)
    W_many, y_many, chunks = rows()
    assert len(chunks) == 4  # chunks of 700 samples; the last 0.2 s is trimmed (edge)
    np.testing.assert_allclose(W_many, W_one, atol=1e-5 * np.abs(W_one).max())
    np.testing.assert_allclose(y_many, y_one, atol=2e-5 * np.abs(tau).max())


def test_bad_inputs_of_the_parts_say_what_was_expected():
    t = np.arange(100) * 0.01
    x = np.zeros((100, 1))
    with pytest.raises(ndo_pin.InvalidInputError, match="at least 16 samples in the log, got 8"):
        filter_motion(t[:8], x[:8], x[:8])
    with pytest.raises(ndo_pin.InvalidInputError, match="strictly increasing time stamps"):
        filter_motion(t[::-1], x, x)
    with pytest.raises(ndo_pin.InvalidInputError, match=r"cutoff \[Hz\] as a real number"):
        filter_motion(t, x, x, cutoff="10")
    with pytest.raises(ndo_pin.InvalidInputError, match="integer stride >= 1, got 0"):
        filter_motion(t, x, x, stride=0)
    with pytest.raises(ndo_pin.InvalidInputError, match="longer than twice the trimmed edge"):
        filter_motion(t, x, x, edge=0.6)
    with pytest.raises(ndo_pin.InvalidInputError, match=r"velocity_scale > 0 \[rad/s\], got 0"):
        Terms(velocity_scale=0.0)
    with pytest.raises(ndo_pin.InvalidInputError, match=r"velocity_scale \[rad/s\] as a real"):
        Terms(velocity_scale="0.01")
    with pytest.raises(ndo_pin.InvalidInputError, match="distinct terms .* 'viscous_viscous'"):
        parse_friction("viscous_viscous")
    with pytest.raises(ndo_pin.InvalidInputError, match="terms joined by '_' .* got 3"):
        parse_friction(3)
