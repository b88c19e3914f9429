"""The shared input checks: known answers and the messages they give."""

from __future__ import annotations

import numpy as np
import pytest

from ndo_pin.checks import (
    finite_number,
    finite_vector,
    integer,
    model_data,
    positive_vector,
    real_array,
)
from ndo_pin.comparison.arms import arm3r, panda_arm
from ndo_pin.errors import InvalidInputError
from ndo_pin.observers.gains import MAX_GAIN, min_symmetric_eigenvalue


def test_finite_number_accepts_real_scalars_and_names_what_it_refuses():
    assert finite_number("dt", 1e-3, "[s]") == 1e-3
    assert type(finite_number("dt", np.float32(0.5))) is float
    assert finite_number("dt", np.array(2.0)) == 2.0
    assert finite_number("n", 3) == 3.0
    with pytest.raises(InvalidInputError, match=r"expected a finite dt \[s\], got inf"):
        finite_number("dt", float("inf"), "[s]")
    with pytest.raises(InvalidInputError, match=r"expected dt \[s\] as a real number, got True"):
        finite_number("dt", True, "[s]")
    with pytest.raises(InvalidInputError, match="as a real number, got '1.5'"):
        finite_number("dt", "1.5")
    with pytest.raises(InvalidInputError, match="within the float range, got an integer of 400"):
        finite_number("n", 10**399)


def test_real_array_and_finite_vector():
    value = np.array([1.0, 2.0])
    assert real_array("x", value, copy=False) is value
    assert real_array("x", value) is not value
    np.testing.assert_array_equal(real_array("x", [1, 2**70]), [1.0, 2.0**70])
    with pytest.raises(InvalidInputError, match="expected x as 2 numbers"):
        real_array("x", [1.0, True], size=2)
    with pytest.raises(InvalidInputError, match="within the float range"):
        real_array("x", [1, 10**400])
    with pytest.raises(InvalidInputError, match=r"expected v of shape \(3,\), got shape \(2,\)"):
        finite_vector("v", [1.0, 2.0], 3)
    with pytest.raises(InvalidInputError, match=r"expected finite values in v, got \[1.0, nan\]"):
        finite_vector("v", [1.0, np.nan], 2)


def test_model_data_reuses_its_own_data_and_refuses_another_models():
    model, other = arm3r().model, panda_arm().model
    data = model.createData()
    assert model_data(model, data) is data
    assert model_data(model, None).M.shape == (3, 3)
    with pytest.raises(InvalidInputError, match="expected data created by this model"):
        model_data(model, other.createData())
    with pytest.raises(InvalidInputError, match="expected data as a pinocchio.Data, got dict"):
        model_data(model, {})


def test_min_symmetric_eigenvalue_closed_form_and_no_overflow():
    # (Y + Yᵀ)/2 of [[2, 3], [1, 2]] is [[2, 2], [2, 2]]: eigenvalues 0 and 4.
    assert abs(min_symmetric_eigenvalue(np.array([[2.0, 3.0], [1.0, 2.0]]))) < 1e-15
    skew = np.array([[1.0, 5.0], [-5.0, 1.0]])  # a skew part does not change it
    np.testing.assert_allclose(min_symmetric_eigenvalue(skew), 1.0, rtol=1e-15)
    huge = 1e308 * np.array([[1.0, 0.0], [0.0, 1.5]])  # Y + Yᵀ itself would overflow
    np.testing.assert_allclose(min_symmetric_eigenvalue(huge), 1e308, rtol=1e-15)
    assert min_symmetric_eigenvalue(np.diag([MAX_GAIN, -1.0])) == -1.0


@pytest.mark.parametrize(("value", "low"), [(0, 0), (7, 1), (np.int64(3), 3), (2**70, 1)])
def test_integers_in_range_pass_as_int(value, low):
    out = integer("n", value, low)
    assert out == value and type(out) is int


@pytest.mark.parametrize("value", [True, np.bool_(True), 3.0, "3", None, np.array(3), 0])
def test_anything_else_is_refused_with_its_name_and_value(value):
    with pytest.raises(InvalidInputError, match=r"^expected n as an integer >= 1, got "):
        integer("n", value, 1)


def test_positive_vector_repeats_a_scalar_and_copies_an_array():
    np.testing.assert_array_equal(positive_vector("dq_max", 2, 3), [2.0, 2.0, 2.0])
    given = np.array([1.0, 0.5])
    out = positive_vector("sigma", given, 2)
    np.testing.assert_array_equal(out, given)
    assert out is not given


@pytest.mark.parametrize(
    ("value", "match"),
    [
        (
            [1.0, 2.0],
            r"expected dq_max as a positive finite scalar or shape \(3,\), got \[1.0, 2.0\]",
        ),
        (0.0, r"positive finite scalar or shape \(3,\), got 0.0"),
        ([1.0, np.inf, 1.0], "positive finite"),
        ("1.0", "expected dq_max as numbers"),  # np.array("1.0", dtype=float) would parse it
        (True, "expected dq_max as numbers"),
    ],
)
def test_positive_vector_refuses_with_the_value(value, match):
    with pytest.raises(InvalidInputError, match=match):
        positive_vector("dq_max", value, 3)


def test_int64_checks_keep_stamps_exact_or_refuse_them():
    from ndo_pin.checks import int64_array, int64_number

    assert int64_number("start_ns", np.int64(-5)) == -5
    for bad in (1.0, "5", None, True, 2**63):
        with pytest.raises(InvalidInputError, match="start_ns"):
            int64_number("start_ns", bad)
    np.testing.assert_array_equal(int64_array("s", [0, 2**63 - 1]), [0, 2**63 - 1])
    np.testing.assert_array_equal(int64_array("s", np.array([3.0, -4.0])), [3, -4])
    for bad in ([0, 2**63], [True, 1], [1.5], [np.nan], ["1"], [1j], np.array([2**63], np.uint64)):
        with pytest.raises(InvalidInputError, match="expected s "):
            int64_array("s", bad)


def test_nested_booleans_are_refused_as_numbers():
    with pytest.raises(InvalidInputError, match="expected q as numbers"):
        real_array("q", [[0.5, True], [1.0, 2.0]])  # NumPy would make True 1.0
