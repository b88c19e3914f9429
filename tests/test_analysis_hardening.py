"""The analysis functions' arguments (issue 18): each bad one is an NdoError naming it.

estimate, bandwidth and design_gain on what a user may pass by mistake; a solver's Rust
panic (a BaseException) is reported as the solver's failure.
"""

from __future__ import annotations

import clarabel
import numpy as np
import pytest

import ndo_pin
from ndo_pin.errors import GainError, IdentificationError, InvalidInputError
from ndo_pin.estimation import estimate, estimate_chunks
from ndo_pin.logs import JointLog, model_joint_names
from ndo_pin.solvers import is_panic, solve


class PanicException(BaseException):
    """What PyO3 raises for a panic in Rust code (pyo3_runtime.PanicException)."""


@pytest.fixture(scope="module")
def log(arm3r):
    rng = np.random.default_rng(3)
    n = 200
    t = np.arange(n) * 1e-3
    q = np.cumsum(rng.normal(size=(n, 3)) * 1e-3, axis=0)
    dq = np.cumsum(rng.normal(size=(n, 3)) * 1e-2, axis=0)
    tau = rng.normal(size=(n, 3))
    return JointLog.from_arrays(t, q, tau, dq=dq, joint_names=model_joint_names(arm3r))


class NaNObserver(ndo_pin.MomentumObserver):
    """A subclass whose update goes wrong from the 50th call on (no fast path for it)."""

    calls = 0

    def update(self, q, dq, tau, dt):
        f_hat = super().update(q, dq, tau, dt)
        self.calls += 1
        return f_hat * np.nan if self.calls >= 50 else f_hat


def test_an_update_loop_returning_nan_is_refused_with_its_time(arm3r, log):
    with pytest.raises(
        InvalidInputError, match=r"finite estimates from NaNObserver.update.*t = 0.05 s"
    ):
        estimate(NaNObserver(arm3r, 45.0), log)
    pieces = [log.rows(0, 30), log.rows(30, 200)]
    with pytest.raises(InvalidInputError, match=r"NaNObserver.update.*t = 0.05 s"):
        list(estimate_chunks(NaNObserver(arm3r, 45.0), pieces))


@pytest.mark.parametrize("bad", [None, np.zeros((5, 3)), "run.csv", {"t": [0, 1]}])
def test_estimate_refuses_a_log_that_is_not_a_joint_log(arm3r, bad):
    with pytest.raises(
        InvalidInputError, match=f"expected log as a JointLog.*got {type(bad).__name__}"
    ):
        estimate(ndo_pin.MomentumObserver(arm3r, 45.0), bad)


def test_estimate_with_log_and_observer_swapped_says_the_order(arm3r, log):
    with pytest.raises(InvalidInputError, match=r"estimate\(observer, log\), the observer first"):
        estimate(log, ndo_pin.MomentumObserver(arm3r, 45.0))


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"chunk_size": "a"}, "chunk_size as an integer >= 1, got 'a'"),
        ({"chunk_size": None}, "chunk_size as an integer >= 1, got None"),
        ({"chunk_size": 2.5}, "chunk_size as an integer >= 1, got 2.5"),
        ({"chunk_size": 0}, "chunk_size as an integer >= 1, got 0"),
        ({"threads": -1}, "threads as an integer from 1 to 256, got -1"),
        ({"threads": "2"}, "threads as an integer from 1 to 256, got '2'"),
        ({"threads": 2.5}, "threads as an integer from 1 to 256, got 2.5"),
        ({"threads": 10**6}, "threads as an integer from 1 to 256, got 1000000"),
    ],
)
def test_estimate_chunk_size_and_threads(arm3r, log, kwargs, match):
    for make in (ndo_pin.MomentumObserver, ndo_pin.NonlinearDisturbanceObserver):
        with pytest.raises(InvalidInputError, match=match):
            estimate(make(arm3r, 45.0), log, **kwargs)


def test_estimate_takes_numpy_integers_for_its_counts(arm3r, log):
    a = estimate(ndo_pin.MomentumObserver(arm3r, 45.0), log, chunk_size=np.int64(7), threads=1)
    b = estimate(ndo_pin.MomentumObserver(arm3r, 45.0), log)
    np.testing.assert_allclose(a.f_hat, b.f_hat, rtol=0, atol=1e-12)


def test_bandwidth_of_a_gain_whose_poles_underflow(arm3r):
    q = np.zeros((2, 3))
    with pytest.raises(GainError, match=r"poles of Y M\(q\)⁻¹ > 0 .* got a slowest pole of 0.0"):
        ndo_pin.bandwidth(arm3r, 5e-324, q)
    skew = np.array([[1.0, 50.0, 0.0], [-50.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
    assert ndo_pin.bandwidth(arm3r, skew, q).slowest > 0  # complex poles: real parts count


CHEAP = {"n_samples": 8, "n_certify": 16}


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"dq_max": 1e300}, GainError, "the gain SDP failed in Clarabel"),
        ({"velocity_noise": 1e300}, GainError, "the gain SDP failed in Clarabel"),
        ({"n_samples": 2**40}, InvalidInputError, "n_samples as an integer from 1 to 4096"),
        ({"n_certify": 2**40}, InvalidInputError, "n_certify as an integer from 1 to 1048576"),
        # Clarabel stops without progress (through cvxpy it called this budget unbounded)
        ({"noise": 1e300}, GainError, r"failed in Clarabel \(InsufficientProgress: it stopped"),
    ],
)
def test_design_gain_refuses_numbers_out_of_scale(arm3r, kwargs, error, match):
    arguments = {"dq_max": 1.0, "noise": 1.0, **CHEAP, **kwargs}
    with pytest.raises(error, match=match):
        ndo_pin.design_gain(arm3r, **arguments)


def test_a_clarabel_panic_in_design_gain_is_a_gain_error(arm3r, monkeypatch):
    class Panicking:  # Clarabel's solver is a Rust type: its methods cannot be patched
        def __init__(self, *args):
            pass

        def solve(self):
            raise PanicException("called `Option::unwrap()` on a `None` value")

    monkeypatch.setattr(clarabel, "DefaultSolver", Panicking)
    with pytest.raises(GainError, match=r"the gain SDP failed: Clarabel panicked \(called"):
        ndo_pin.design_gain(arm3r, 1.0, noise=1.0, **CHEAP)


def test_solve_lets_interrupts_through_and_names_the_problem():
    class Problem:
        status = "optimal"

        def __init__(self, exc):
            self.exc = exc

        def solve(self, solver):
            if self.exc is not None:
                raise self.exc

    assert solve(Problem(None), "the SDP", IdentificationError) == "optimal"
    for exc in (KeyboardInterrupt(), SystemExit(3)):
        with pytest.raises(type(exc)):
            solve(Problem(exc), "the SDP", IdentificationError)
    with pytest.raises(IdentificationError, match=r"the SDP failed in Clarabel \(ValueError: Pro"):
        solve(Problem(ValueError("Problem data contains NaN")), "the SDP", IdentificationError)
    with pytest.raises(IdentificationError, match="the SDP failed: Clarabel panicked"):
        solve(Problem(PanicException("index out of bounds")), "the SDP", IdentificationError)
    assert is_panic(PanicException()) and not is_panic(KeyboardInterrupt())
