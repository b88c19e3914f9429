"""JointLog's and record's arguments: each bad value one LogError/InvalidInputError naming it.

Every case here raised a NumPy or Python exception, or was accepted silently (issue 18).
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import ndo_pin.sim as sim
from ndo_pin.errors import InvalidInputError, LogError
from ndo_pin.logs import JointLog, LogCleaningWarning, record
from ndo_pin.logs.velocity import velocity_from_positions

N = 20
T = np.arange(N) * 1e-3
Q = np.random.default_rng(0).normal(size=(N, 2))
TAU = np.random.default_rng(1).normal(size=(N, 2))


@pytest.mark.parametrize("build", ["arrays", "stamps"])
def test_zero_rows_are_refused_by_name(build):
    empty = np.zeros((0, 2))
    with pytest.raises(LogError, match=r"arrays: expected .*(0 rows|N >= 1, got \(0,\))"):
        if build == "arrays":
            JointLog.from_arrays([], empty, empty)
        else:
            JointLog.from_stamps(np.zeros(0, np.int64), empty, empty)


@pytest.mark.parametrize(
    ("value", "match"),
    [
        ("x", r"start_ns \[ns\] as an integer, got 'x'"),
        (float("nan"), r"start_ns \[ns\] as an integer, got nan"),
        (None, r"start_ns \[ns\] as an integer, got None"),
        (10**30, r"start_ns \[ns\] within int64"),
        (2**63 - 10, r"start_ns \+ t·1e9 within int64"),  # stamps_ns would overflow
    ],
)
def test_start_ns_must_be_an_int64_stamp(value, match):
    with pytest.raises(LogError, match=match):
        JointLog.from_arrays(T, Q, TAU, start_ns=value)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"joint_names": 5}, r"expected joint_names as a list of strings, got 5"),
        ({"joint_names": "ab"}, r"expected joint_names as a list of strings, got 'ab'"),
        ({"joint_names": [1, 2]}, r"expected joint_names as strings"),
        ({"malformed": "x"}, r"expected malformed as an integer >= 0, got 'x'"),
        ({"malformed": -5}, r"expected malformed as an integer >= 0, got -5"),
        ({"labels": "sample"}, r"expected labels as one string per sample"),
    ],
)
def test_names_counts_and_labels_are_checked(kwargs, match):
    with pytest.raises(LogError, match=match):
        JointLog.from_arrays(T, Q, TAU, **kwargs)


def test_complex_stamps_and_nested_booleans_are_refused():
    with pytest.raises(LogError, match=r"expected t as numbers \(real: not complex"):
        JointLog.from_arrays(T + 1j, Q, TAU)  # NumPy would drop the imaginary part
    nested = Q.tolist()
    nested[3][1] = True  # NumPy would make it 1.0
    with pytest.raises(LogError, match=r"expected q as numbers .*not complex, strings or booleans"):
        JointLog.from_arrays(T, nested, TAU)


def test_stamps_are_exact_integers_or_refused():
    q, tau = Q[:3], TAU[:3]
    with pytest.raises(LogError, match=r"stamps_ns within int64 \(< 2\*\*63\), got the unsigned"):
        JointLog.from_stamps(np.array([2**63, 2**63 + 10, 2**63 + 20], np.uint64), q, tau)
    with pytest.raises(LogError, match=r"expected stamps_ns as integers .* got 0.5 at index 1"):
        JointLog.from_stamps(np.array([0.0, 0.5, 1.0]), q, tau)  # would truncate to 0 ns
    whole = JointLog.from_stamps(np.array([0.0, 1e6, 2e6]), q, tau)  # floats holding integers
    np.testing.assert_array_equal(whole.stamps_ns, [0, 1_000_000, 2_000_000])


def test_a_292_year_step_is_not_taken_for_11_ns():
    # int64 subtraction wraps 2**63 - 1 - (-2**63 + 10) to a few ns; the stamp is absurd.
    stamps = np.array([2**63 - 1, -(2**63) + 10, -(2**63) + 1010])
    with pytest.warns(LogCleaningWarning, match="1 absurd stamp"):
        log = JointLog.from_stamps(stamps, Q[:3], TAU[:3])
    assert log.start_ns == -(2**63) + 10
    np.testing.assert_array_equal(log.stamps_ns, [-(2**63) + 10, -(2**63) + 1010])
    with pytest.raises(LogError, match=r"span more than int64 ns \(292 years\)"):
        JointLog.from_stamps(np.array([-(2**63) + 1, 2**63 - 1]), Q[:2], TAU[:2])


def test_velocity_from_denormal_steps_is_refused():
    log = JointLog.from_arrays(np.arange(N) * 5e-324, Q, TAU)
    with pytest.raises(LogError, match=r"median step >= 1e-09 s, got a median step of 5e-324"):
        log.with_velocity_from_positions()
    with pytest.raises(LogError, match=r"strictly increasing t"):
        velocity_from_positions(T[::-1], Q)


@pytest.fixture(scope="module")
def run():
    return sim.simulate(sim.FRICTION_PAYLOAD, duration=0.1)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"torque_constant": [1, 2]}, r"expected torque_constant \[N·m/A\] as a positive"),
        ({"torque_constant": 0.0}, r"expected torque_constant \[N·m/A\] as a positive"),
        ({"torque_offset": [1, 2]}, r"expected torque_offset \[N·m\] of shape \(3,\)"),
        ({"torque_offset": "x"}, r"expected torque_offset \[N·m\] as 3 numbers"),
        ({"seed": -1}, r"expected seed as an integer >= 0, got -1"),
        ({"seed": 1.5}, r"expected seed as an integer >= 0, got 1.5"),
        ({"start_ns": 2**70}, r"expected start_ns \[ns\] within int64"),
        ({"start_ns": "x"}, r"expected start_ns \[ns\] as an integer"),
        ({"jitter": "x"}, r"expected jitter as a real number"),
        ({"repeat_probability": None}, r"expected repeat_probability as a real number"),
    ],
)
def test_record_checks_its_arguments(run, arm3r, kwargs, match):
    with pytest.raises(InvalidInputError, match=match):
        record(run, arm3r, **kwargs)


def test_record_still_takes_per_joint_offsets_and_gains(run, arm3r):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        log = record(run, arm3r, torque_offset=[0.1, 0.2, 0.3], torque_constant=2, seed=3)
    np.testing.assert_allclose(log.tau, np.asarray(run.tau) + np.array([0.1, 0.2, 0.3]), atol=1e-12)
