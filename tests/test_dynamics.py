"""Nominal dynamics: CRBA against the paper's eq. (2) and identities checked two ways."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import ndo_pin
from ndo_pin import dynamics
from ndo_pin.models.arm3r import eq22_bound, paper_constants

RNG = np.random.default_rng(7)
POSES = [np.array([0.0, np.pi / 2, 0.0]), *RNG.uniform(-2.0, 2.0, size=(8, 3))]


def _constants_from_model(model):
    """J1…J4, X1…X3 of eq. (2) from the URDF's own link inertias, derived independently."""
    link1, link2, link3 = (model.inertias[j] for j in (1, 2, 3))
    l2 = model.jointPlacements[3].translation[0]  # joint 3 sits at the end of link 2
    m2, m3 = link2.mass, link3.mass
    a2, a3 = link2.lever[0], link3.lever[0]
    ax2, t2 = link2.inertia[0, 0], link2.inertia[2, 2]  # axial, transverse (about z)
    ax3, t3 = link3.inertia[0, 0], link3.inertia[2, 2]
    p2, p3 = link2.inertia[1, 1], link3.inertia[1, 1]  # about the pitch axis
    j1 = link1.inertia[2, 2] + 0.5 * (m2 * a2**2 + ax2 + t2 + m3 * l2**2 + m3 * a3**2 + ax3 + t3)
    return {
        "J1": j1,
        "J2": m2 * a2**2 + p2 + m3 * (l2**2 + a3**2) + p3,
        "J3": m3 * a3**2 + p3,
        "J4": m3 * a3**2 + p3,
        "X1": 0.5 * (m2 * a2**2 + t2 - ax2 + m3 * l2**2),
        "X2": m3 * l2 * a3,
        "X3": 0.5 * (m3 * a3**2 + t3 - ax3),
    }


def _eq2(k, q):
    _, q2, q3 = q
    m11 = (
        k["J1"]
        + k["X1"] * np.cos(2 * q2)
        + k["X2"] * np.cos(q3)
        + k["X2"] * np.cos(2 * q2 + q3)
        + k["X3"] * np.cos(2 * q2 + 2 * q3)
    )
    m22, m23, m33 = k["J2"] + 2 * k["X2"] * np.cos(q3), k["J3"] + k["X2"] * np.cos(q3), k["J4"]
    return np.array([[m11, 0.0, 0.0], [0.0, m22, m23], [0.0, m23, m33]])


@pytest.mark.parametrize("q", POSES)
def test_crba_equals_eq2_to_machine_precision(arm3r, q):
    mass = dynamics.mass_matrix(arm3r, q)
    np.testing.assert_allclose(mass, _eq2(_constants_from_model(arm3r), q), rtol=0, atol=1e-13)


def test_library_constants_match_the_urdf_derivation(arm3r):
    np.testing.assert_allclose(
        list(paper_constants()), list(_constants_from_model(arm3r).values()), rtol=1e-12
    )


def test_eq22_values():
    k = paper_constants()
    expected = 2 * (k.X1 + k.X2 + k.X3) * 2.0 + 2 * (3 * k.X2 + k.X3) * 3.0
    np.testing.assert_allclose(eq22_bound((1.0, 2.0, 3.0)), expected, rtol=1e-15)
    np.testing.assert_allclose(eq22_bound((1.0, 1.0, 1.0)), 11.9905, rtol=1e-12)


def test_crba_binding_returns_full_symmetric_matrix(arm3r):
    mass = pin.crba(arm3r, arm3r.createData(), POSES[3])
    assert np.abs(np.tril(mass, -1)).max() > 0.1  # the lower triangle is filled
    np.testing.assert_array_equal(mass, mass.T)


@pytest.mark.parametrize("name", ["arm3r", "xarm7", "kinova"])
def test_identities_two_ways_on_fresh_data(name):
    model = ndo_pin.load_model(name)
    q = pin.randomConfiguration(model, -np.ones(model.nq), np.ones(model.nq))
    dq, ddq = RNG.normal(size=model.nv), RNG.normal(size=model.nv)
    mass = dynamics.mass_matrix(model, q)
    nle = dynamics.nonlinear_effects(model, q, dq)
    g = dynamics.gravity(model, q)
    c = dynamics.coriolis_matrix(model, q, dq)
    tol = {"rtol": 0, "atol": 1e-10}
    # RNEA(q, q̇, q̈) = M q̈ + C q̇ + G, each term from a different algorithm and fresh Data.
    np.testing.assert_allclose(
        pin.rnea(model, model.createData(), q, dq, ddq), mass @ ddq + nle, **tol
    )
    np.testing.assert_allclose(nle, c @ dq + g, **tol)
    np.testing.assert_allclose(g, pin.rnea(model, model.createData(), q, 0 * dq, 0 * dq), **tol)
    np.testing.assert_allclose(
        pin.aba(model, model.createData(), q, dq, nle + mass @ ddq), ddq, rtol=0, atol=1e-8
    )


@pytest.mark.parametrize("name", ["arm3r", "xarm7"])
def test_mass_matrix_derivative_by_central_differences(name):
    model = ndo_pin.load_model(name)
    data = model.createData()
    q = pin.randomConfiguration(model, -np.ones(model.nq), np.ones(model.nq))
    dq = RNG.normal(size=model.nv)
    h = 1e-6
    numeric = (
        dynamics.mass_matrix(model, pin.integrate(model, q, h * dq), data).copy()
        - dynamics.mass_matrix(model, pin.integrate(model, q, -h * dq), data)
    ) / (2 * h)
    analytic = dynamics.mass_matrix_derivative(model, q, dq)
    # Central differences: error O(h²)·|M'''| plus rounding ~1e-16/h.
    np.testing.assert_allclose(analytic, numeric, rtol=0, atol=1e-7)
    c = dynamics.coriolis_matrix(model, q, dq)
    # Skew-symmetry of Ṁ − 2C, the property the Lyapunov argument uses.
    skew = analytic - 2 * c
    np.testing.assert_allclose(skew, -skew.T, rtol=0, atol=1e-10)


_Q_ONLY = {"mass_matrix": dynamics.mass_matrix, "gravity": dynamics.gravity}
_WITH_DQ = {
    "nonlinear_effects": dynamics.nonlinear_effects,
    "coriolis_matrix": dynamics.coriolis_matrix,
    "mass_matrix_derivative": dynamics.mass_matrix_derivative,
}
_BAD_Q = [
    (np.zeros(2), r"expected q of shape \(3,\), got shape \(2,\)"),
    ([0.0, np.nan, 0.0], r"expected finite values in q, got \[0.0, nan, 0.0\]"),
    ([0.0, 1j, 0.0], r"expected q as 3 numbers \(real: not complex"),
    (["0", "0", "0"], r"expected q as 3 numbers"),
]
_BAD_DQ = [
    (np.zeros(4), r"expected dq of shape \(3,\), got shape \(4,\)"),
    ([0.0, 0.0, np.inf], r"expected finite values in dq, got \[0.0, 0.0, inf\]"),
]
_CASES = (
    [(f, q, None, m) for f in _Q_ONLY for q, m in _BAD_Q]
    + [(f, q, np.zeros(3), m) for f in _WITH_DQ for q, m in _BAD_Q]
    + [(f, np.zeros(3), dq, m) for f in _WITH_DQ for dq, m in _BAD_DQ]
)


@pytest.mark.parametrize(("name", "q", "dq", "match"), _CASES)
def test_bad_input_is_an_invalid_input_error_naming_the_argument(arm3r, name, q, dq, match):
    args = (q,) if dq is None else (q, dq)
    with pytest.raises(ndo_pin.InvalidInputError, match=match):
        {**_Q_ONLY, **_WITH_DQ}[name](arm3r, *args)
