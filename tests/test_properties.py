"""Property tests (hypothesis, derandomized: seeded and offline) of every public function
that takes numbers or a model: bad input (wrong shapes, dtypes, NaN/inf, huge values, complex,
strings, None) raises an NdoError subclass with a message and leaves the state as it was;
good input never raises.

``NDO_FUZZ_EXAMPLES`` scales the number of examples (default: 120 per property)."""

from __future__ import annotations

import math
import os

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import ndo_pin
from ndo_pin import dynamics
from ndo_pin.errors import GainError, NdoError
from ndo_pin.models import as_model
from ndo_pin.observers.gains import MAX_GAIN, gain_matrix
from ndo_pin.observers.momentum import momentum_gain

EXAMPLES = int(os.environ.get("NDO_FUZZ_EXAMPLES", "120"))
SETTINGS = settings(
    max_examples=EXAMPLES,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
MODEL = ndo_pin.load_model("arm3r")
N = 3

finite = st.floats(-10.0, 10.0, allow_nan=False)
good_vector = hnp.arrays(np.float64, N, elements=finite) | st.lists(finite, min_size=N, max_size=N)
weird_scalar = st.sampled_from(
    [np.nan, np.inf, -np.inf, 10**400, -(10**400), 1j, "1.0", "abc", "", None, True, b"1",
     [], {}, object(), 1e308, -1e308]
)  # fmt: skip
bad_vector = st.one_of(
    hnp.arrays(np.float64, st.integers(0, 6).filter(lambda n: n != N), elements=finite),
    hnp.arrays(np.float64, (N, 1), elements=finite),
    hnp.arrays(np.complex128, N, elements=st.complex_numbers(max_magnitude=10, allow_nan=False)),
    hnp.arrays(np.float64, N, elements=st.sampled_from([np.nan, np.inf, -np.inf])),
    st.lists(weird_scalar, min_size=N, max_size=N).filter(lambda v: any(_not_real(x) for x in v)),
    st.lists(st.text(max_size=3), min_size=N, max_size=N),
    weird_scalar,
    st.just([[1.0, 2.0], [3.0]]),
)
good_dt = st.floats(1e-5, 0.1)
bad_dt = st.one_of(
    st.floats(max_value=0.0), st.just(np.nan), st.just(np.inf), weird_scalar, st.just([1e-3])
)


def _positive_real(x) -> bool:
    """Oracle: a dt that update must accept (a positive, finite float or int in range)."""
    if isinstance(x, bool) or not isinstance(x, float | int):
        return False
    try:
        return 0.0 < float(x) < math.inf
    except OverflowError:
        return False


def _not_real(x) -> bool:
    """True where ndo_pin must refuse the value inside a vector (oracle of this test)."""
    if isinstance(x, bool) or not isinstance(x, int | float):
        return True
    return not (isinstance(x, float) and np.isfinite(x)) and not (
        isinstance(x, int) and abs(x) < 1e300
    )


OBSERVERS = [
    lambda: ndo_pin.NonlinearDisturbanceObserver(MODEL, gain=50.0),
    lambda: ndo_pin.NonlinearDisturbanceObserver(MODEL, gain=20.0, method="implicit"),
    lambda: ndo_pin.MomentumObserver(MODEL, gain=30.0),
    lambda: ndo_pin.LinearDisturbanceObserver(MODEL, bandwidth=40.0, order=2),
]


def _snapshot(observer):
    q = None if observer._q is None else observer._q.copy()
    dq = None if observer._dq is None else observer._dq.copy()
    return observer.estimate, q, dq


def _same(a, b):
    for x, y in zip(a, b, strict=True):
        if x is None or y is None:
            assert x is None and y is None
        else:
            np.testing.assert_array_equal(x, y)


call = st.tuples(
    st.booleans(),  # a good call?
    st.sampled_from(["q", "dq", "tau", "dt"]),  # which argument is bad when it is not
    good_vector,
    good_vector,
    good_vector,
    good_dt,
    st.one_of(bad_vector, bad_dt),
)


@pytest.mark.parametrize("make", OBSERVERS, ids=["ndo", "ndo_implicit", "momentum", "dob"])
@SETTINGS
@given(calls=st.lists(call, min_size=1, max_size=8))
def test_update_rejects_bad_input_unchanged_and_accepts_good(make, calls):
    observer, twin = make(), make()  # the twin only ever sees the good calls
    for good, which, q, dq, tau, dt, bad in calls:
        arguments = {"q": q, "dq": dq, "tau": tau, "dt": dt}
        if good:
            np.testing.assert_array_equal(observer.update(**arguments), twin.update(**arguments))
            continue
        if which == "dt" and _positive_real(bad):
            continue  # a valid dt drawn by chance
        arguments[which] = bad
        before = _snapshot(observer)
        with pytest.raises(NdoError) as info:
            observer.update(**arguments)
        assert str(info.value)
        _same(before, _snapshot(observer))


@pytest.mark.parametrize("make", OBSERVERS[::2], ids=["ndo", "momentum"])
@SETTINGS
@given(
    q=st.one_of(good_vector, bad_vector, st.none()),
    dq=st.one_of(good_vector, bad_vector, st.none()),
    estimate=st.one_of(good_vector, bad_vector, st.none()),
)
def test_reset(make, q, dq, estimate):
    observer = make()
    observer.reset([0.1, 0.2, 0.3], [0.0, 0.0, 0.0], [1.0, 2.0, 3.0])
    before = _snapshot(observer)
    valid = [v is None or _good(v) for v in (q, dq, estimate)]
    if all(valid) and ((q is None) == (dq is None)):
        observer.reset(q, dq, estimate)
        assert observer.primed == (q is not None)
        return
    with pytest.raises(NdoError) as info:
        observer.reset(q, dq, estimate)
    assert str(info.value)
    _same(before, _snapshot(observer))


def _good(value) -> bool:
    """Oracle: a real, finite vector of length N (lists of Python floats or a float array)."""
    if isinstance(value, np.ndarray):
        return value.dtype == np.float64 and value.shape == (N,) and np.all(np.isfinite(value))
    if isinstance(value, list) and len(value) == N:
        return all(isinstance(x, float) and np.isfinite(x) for x in value)
    return False


gain_value = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(-(10**400), 10**400),
    weird_scalar,
    hnp.arrays(np.float64, st.sampled_from([(N,), (N, N), (2, 2)]), elements=st.floats(-1e3, 1e3)),
    hnp.arrays(np.float64, (N, N), elements=st.sampled_from([1e308, -1e308, 1e200, 0.0])),
    hnp.arrays(np.complex128, (N, N), elements=st.complex_numbers(max_magnitude=5)),
)


@SETTINGS
@given(gain=gain_value)
def test_gains_are_a_valid_matrix_or_a_gain_error(gain):
    for build in (gain_matrix, momentum_gain):
        try:
            matrix = build(N, gain)
        except GainError as exc:
            assert str(exc)
            continue
        assert matrix.shape == (N, N) and not matrix.flags.writeable
        assert np.all(np.isfinite(matrix)) and np.abs(matrix).max() <= MAX_GAIN
        symmetric = (matrix + matrix.T) / (2 * np.abs(matrix).max())
        assert np.linalg.eigvalsh(symmetric)[0] > 0


@SETTINGS
@given(
    q=st.one_of(good_vector, bad_vector),
    tau=st.one_of(good_vector, bad_vector),
    frame=st.one_of(st.sampled_from(["tip", "link2", "nope", "", True, None, 1.5, -1, 10**9]),
                    st.integers(0, MODEL.nframes - 1)),
    rcond=st.one_of(st.floats(0.0, 0.99), weird_scalar, st.floats(1.0, 1e9)),
    damping=st.one_of(st.floats(0.0, 10.0), weird_scalar, st.floats(max_value=-1e-9)),
    force_only=st.one_of(st.booleans(), st.just("yes"), st.none()),
)  # fmt: skip
def test_estimate_wrench(q, tau, frame, rcond, damping, force_only):
    try:
        result = ndo_pin.estimate_wrench(
            MODEL, q, tau, frame, rcond=rcond, damping=damping, force_only=force_only
        )
    except NdoError as exc:
        assert str(exc)
        valid = _good(q) and _good(tau) and isinstance(force_only, bool)
        valid = valid and isinstance(rcond, float) and 0.0 <= rcond < 1.0
        valid = valid and isinstance(damping, float) and 0.0 <= damping <= 1e100
        valid = valid and ((isinstance(frame, str) and MODEL.existFrame(frame)) or (
            type(frame) is int and 0 <= frame < MODEL.nframes))  # fmt: skip
        assert not valid, f"a good input was refused: {exc}"
        return
    for array in (result.wrench, result.residual, result.singular_values):
        assert np.all(np.isfinite(array))


@SETTINGS
@given(source=st.one_of(weird_scalar, st.integers(), st.binary(max_size=4), st.lists(st.none())))
def test_a_model_argument_is_a_model_or_an_ndo_error(source):
    for take in (
        as_model,
        ndo_pin.load_model,
        lambda s: ndo_pin.MomentumObserver(s),
        lambda s: dynamics.gravity(s, np.zeros(N)),
    ):
        with pytest.raises(NdoError) as info:
            take(source)
        if not isinstance(source, str):  # a string is a name: refused as an unknown one
            assert type(source).__name__ in str(info.value)
        assert str(info.value)


@SETTINGS
@given(name=st.text(max_size=12))
def test_any_robot_name_is_a_model_or_an_ndo_error(name):
    try:
        assert isinstance(ndo_pin.load_model(name), pin.Model)
    except NdoError as exc:
        assert str(exc)


@settings(SETTINGS, max_examples=max(10, EXAMPLES // 6))
@given(
    dq_max=st.one_of(st.floats(0.1, 3.0), good_vector, bad_vector, st.floats(max_value=0.0)),
    margin=st.one_of(st.floats(0.0, 1.0), weird_scalar, st.floats(max_value=-1e-9)),
    n_samples=st.one_of(st.integers(1, 8), st.sampled_from([0, -1, "16", 4.0, None, True])),
    n_refine=st.one_of(st.integers(0, 1), st.sampled_from([-1, "1", 1.5, None])),
    seed=st.one_of(st.integers(0, 10), st.sampled_from([-1, "0", None, 1.5])),
)
def test_certify_arguments(dq_max, margin, n_samples, n_refine, seed):
    arguments = {"margin": margin, "n_samples": n_samples, "n_refine": n_refine, "seed": seed}
    try:
        result = ndo_pin.certify(MODEL, 50.0, dq_max, **arguments)
    except NdoError as exc:
        assert str(exc)
        return
    assert np.isfinite(result.c_min) and result.c_min >= 0.0


# --- analysis on degenerate logs (issue 18): an NdoError or a finite answer, never a foreign
# exception or NaN. Logs: 2 to 40 samples, constant or absurd values, huge or tiny steps.

ANALYSIS = max(10, EXAMPLES // 4)
level = st.sampled_from([0.0, 1e-300, 1e-12, 1.0, 1e6, 1e12, 1e150])


@st.composite
def degenerate_log(draw):
    n = draw(st.integers(2, 40))
    dt = draw(st.sampled_from([5e-324, 1e-300, 1e-9, 1e-3, 1.0, 1e6, 1e150]))
    t = np.arange(n) * dt if dt * n < 1e300 else np.linspace(0.0, 1e300, n)
    kind = draw(st.sampled_from(["constant", "random", "step", "alternating"]))
    rng = np.random.default_rng(draw(st.integers(0, 2**16)))
    scale = [draw(level) for _ in range(3)]  # q, dq, tau
    if kind == "constant":
        columns = [np.full((n, N), s) for s in scale]
    elif kind == "random":
        columns = [rng.normal(size=(n, N)) * s for s in scale]
    elif kind == "step":
        late = (np.arange(n) >= n // 2)[:, None] * np.ones((n, N))
        columns = [late * s for s in scale]
    else:
        columns = [(-1.0) ** np.arange(n)[:, None] * s * np.ones((n, N)) for s in scale]
    q, dq, tau = columns
    return t, q, dq, tau


def _joint_log(t, q, dq, tau):
    from ndo_pin.logs import JointLog, model_joint_names

    return JointLog.from_arrays(t, q, tau, dq=dq, joint_names=model_joint_names(MODEL))


@settings(SETTINGS, max_examples=ANALYSIS)
@given(
    arrays=degenerate_log(),
    kind=st.sampled_from(["momentum", "ndo", "ndo_implicit", "dob"]),
    chunk=st.sampled_from([1, 3, 16384]),
)
def test_estimate_on_degenerate_logs_is_finite_or_an_ndo_error(arrays, kind, chunk):
    make = {
        "momentum": lambda: ndo_pin.MomentumObserver(MODEL, 45.0),
        "ndo": lambda: ndo_pin.NonlinearDisturbanceObserver(MODEL, 50.0),
        "ndo_implicit": lambda: ndo_pin.NonlinearDisturbanceObserver(MODEL, 5.0, method="implicit"),
        "dob": lambda: ndo_pin.LinearDisturbanceObserver(MODEL, 40.0),
    }[kind]
    try:
        log = _joint_log(*arrays)
        result = ndo_pin.estimate(make(), log, chunk_size=chunk)
    except NdoError as exc:
        assert str(exc)
        return
    assert result.f_hat.shape == (len(log), N) and np.all(np.isfinite(result.f_hat))


@settings(SETTINGS, max_examples=ANALYSIS)
@given(
    gain=st.one_of(level, st.floats(1e-320, 1e-300), weird_scalar, hnp.arrays(np.float64, (N, N),
                   elements=st.floats(-1e3, 1e3, allow_nan=False))),
    q=st.one_of(hnp.arrays(np.float64, (4, N), elements=st.floats(-1e6, 1e6, allow_nan=False)),
                bad_vector),
)  # fmt: skip
def test_bandwidth_is_positive_and_finite_or_an_ndo_error(gain, q):
    try:
        result = ndo_pin.bandwidth(MODEL, gain, q)
    except NdoError as exc:
        assert str(exc)
        return
    assert 0.0 < result.slowest <= result.fastest < math.inf
    assert 0.0 < result.settling_time < math.inf and result.eigenvector_condition >= 1.0


@settings(SETTINGS, max_examples=ANALYSIS)
@given(
    factors=st.lists(st.one_of(good_vector, bad_vector, level, st.floats(-2.0, 2.0)),
                     min_size=3, max_size=3),
    low=st.one_of(st.floats(-10, 10), weird_scalar),
    high=st.one_of(st.floats(-10, 10), weird_scalar),
)  # fmt: skip
def test_study_inputs_are_physical_or_an_ndo_error(factors, low, high):
    from ndo_pin.study import Range, perturbed_model

    try:
        actual = perturbed_model(MODEL, *factors)
    except NdoError as exc:
        assert str(exc)
    else:
        for body in range(1, MODEL.njoints):
            assert actual.inertias[body].mass > 0.0
            assert np.all(np.linalg.eigvalsh(actual.inertias[body].inertia) >= 0.0)
    try:
        r = Range(low, high)
    except NdoError as exc:
        assert str(exc)
    else:
        assert math.isfinite(r.low) and math.isfinite(r.high) and r.low <= r.high
