"""Issue 10's defects in the algorithms' inputs: each raised something other than an NdoError
(OverflowError, LinAlgError, TypeError, boost::bad_get, AttributeError) or was silently
accepted (complex values, frame=True, n_refine=-1). Each case here failed before the fix."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import ndo_pin
from ndo_pin import dynamics
from ndo_pin.errors import GainError, InvalidInputError, NdoError
from ndo_pin.models import as_model
from ndo_pin.observers.gains import MAX_GAIN

HUGE = 10**400  # a Python int beyond the float range: float() raises OverflowError
Z3 = np.zeros(3)
OBSERVERS = (
    ndo_pin.NonlinearDisturbanceObserver,
    ndo_pin.MomentumObserver,
    ndo_pin.LinearDisturbanceObserver,
    ndo_pin.SlidingModeObserver,
    ndo_pin.KalmanDisturbanceObserver,
    ndo_pin.FilteredDynamicsObserver,
)


def _primed(cls, model):
    observer = cls(model)
    observer.reset(Z3, Z3, estimate=[0.5, 0.5, 0.5])
    return observer


def _unchanged(observer, model):
    """The rejected call left the estimate and the previous sample as they were."""
    np.testing.assert_array_equal(observer.estimate, [0.5, 0.5, 0.5])
    reference = _primed(type(observer), model)
    sample = (np.full(3, 0.01), np.full(3, 0.1), np.ones(3), 1e-3)
    np.testing.assert_array_equal(observer.update(*sample), reference.update(*sample))


@pytest.mark.parametrize("cls", OBSERVERS)
@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"q": [HUGE, 0, 0]}, r"q within the float range"),
        ({"tau": [0, HUGE, 0]}, r"tau within the float range"),
        ({"dt": HUGE}, r"dt \[s\] within the float range, got an integer of 401 digits"),
        ({"dq": np.array([1j, 0, 0])}, r"dq as 3 numbers \(real: not complex"),
        ({"tau": np.zeros(3, dtype=complex)}, r"tau as 3 numbers \(real: not complex"),
        ({"q": ["0", "0", "0"]}, "not complex, strings or booleans"),
        ({"q": [True, 0.5, 0.5]}, "not complex, strings or booleans"),
        ({"dt": "0.001"}, r"expected dt as a number of seconds.*got '0.001'"),
        ({"dt": 1e-3j}, "expected dt as a number of seconds"),
    ],
)
def test_update_refuses_overflow_complex_and_strings(arm3r, cls, kwargs, match):
    observer = _primed(cls, arm3r)
    good = {"q": Z3, "dq": Z3, "tau": Z3, "dt": 1e-3}
    with pytest.raises(InvalidInputError, match=match):
        observer.update(**{**good, **kwargs})
    _unchanged(observer, arm3r)


@pytest.mark.parametrize("cls", OBSERVERS)
@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"q": [HUGE, 0, 0], "dq": Z3}, "q within the float range"),
        ({"q": Z3, "dq": np.array([0, 2j, 0])}, "dq as 3 numbers"),
        ({"estimate": [0, 0, HUGE]}, "estimate within the float range"),
        ({"estimate": np.ones(3, dtype=complex)}, "estimate as 3 numbers"),
    ],
)
def test_reset_refuses_overflow_and_complex(arm3r, cls, kwargs, match):
    observer = _primed(cls, arm3r)
    with pytest.raises(InvalidInputError, match=match):
        observer.reset(**kwargs)
    _unchanged(observer, arm3r)


@pytest.mark.parametrize(
    ("cls", "kwargs", "match"),
    [
        (ndo_pin.NonlinearDisturbanceObserver, {"gain": HUGE}, "positive finite scalar gain c"),
        (ndo_pin.NonlinearDisturbanceObserver, {"gain": 1e308 * np.eye(3)}, "magnitude <= 1e"),
        (ndo_pin.NonlinearDisturbanceObserver, {"gain": 2j}, "positive float or an"),
        (ndo_pin.NonlinearDisturbanceObserver, {"gain": np.eye(3) * 1j}, "not complex"),
        (ndo_pin.NonlinearDisturbanceObserver, {"gain": 2 * MAX_GAIN}, "at most 1e"),
        (ndo_pin.MomentumObserver, {"gain": HUGE}, "positive finite gain"),
        (ndo_pin.MomentumObserver, {"gain": 1e308 * np.eye(3)}, "magnitude <= 1e"),
        (ndo_pin.MomentumObserver, {"gain": True}, "positive float"),
        (ndo_pin.LinearDisturbanceObserver, {"bandwidth": HUGE}, "positive finite bandwidth"),
        (ndo_pin.LinearDisturbanceObserver, {"bandwidth": "45"}, "as a number"),
    ],
)
def test_gains_refuse_overflow_instead_of_linalg_errors(arm3r, cls, kwargs, match):
    with pytest.raises(GainError, match=match):
        cls(arm3r, **kwargs)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"order": np.array([1, 2])}, r"order of 1 or 2, got array\(\[1, 2\]\)"),
        ({"order": 2.0}, "order of 1 or 2"),
        ({"order": True}, "order of 1 or 2"),
        ({"nominal": ["rigid_body"]}, "nominal in"),
        ({"nominal": "decoupled", "q_ref": [HUGE, 0, 0]}, "q_ref within the float range"),
        ({"nominal": "decoupled", "q_ref": [1j, 0, 0]}, "q_ref as 3 numbers"),
    ],
)
def test_linear_dob_constructor(arm3r, kwargs, match):
    with pytest.raises(InvalidInputError, match=match):
        ndo_pin.LinearDisturbanceObserver(arm3r, **kwargs)


def test_absurd_priming_sample_is_refused_and_a_stored_one_is_named():
    panda = ndo_pin.load_model("panda")
    observer = ndo_pin.NonlinearDisturbanceObserver(panda)
    zero, absurd = np.zeros(9), pin.neutral(panda)
    absurd[7] = 1e200  # a finger 1e200 m open: finite, but M(q) overflows
    with pytest.raises(InvalidInputError, match="finite dynamics to prime the observer"):
        observer.update(absurd, zero, zero, 1e-3)
    assert not observer.primed
    with pytest.raises(InvalidInputError, match="finite dynamics to reset"):
        observer.reset(absurd, zero)
    assert not observer.primed
    # Stored by an update (the momentum step does not use the new q until the next one):
    # the next good sample's rejection names the stored sample and says what to do.
    observer.update(pin.neutral(panda), zero, zero, 1e-3)
    observer.update(absurd, zero, zero, 1e-3)
    with pytest.raises(InvalidInputError, match=r"STORED previous sample \(q = \[.*1e\+200.*reset"):
        observer.update(pin.neutral(panda), zero, zero, 1e-3)
    observer.reset()
    observer.update(pin.neutral(panda), zero, zero, 1e-3)
    assert np.all(np.isfinite(observer.update(pin.neutral(panda), zero, zero, 1e-3)))


@pytest.mark.parametrize("source", [None, 3.0, [1, 2], object()])
def test_a_model_argument_that_is_not_a_model_is_refused_everywhere(arm3r, source):
    name = type(source).__name__
    calls = [
        lambda: ndo_pin.certify(source),
        lambda: ndo_pin.estimate_wrench(source, Z3, Z3),
        lambda: ndo_pin.NonlinearDisturbanceObserver(source),
        lambda: ndo_pin.MomentumObserver(source),
        lambda: ndo_pin.LinearDisturbanceObserver(source),
        lambda: dynamics.gravity(source, Z3),
        lambda: as_model(source),
    ]
    for call in calls:
        with pytest.raises(InvalidInputError, match=f"pinocchio.Model, a robot name.*got {name}"):
            call()


def test_names_and_paths_are_accepted_wherever_a_model_is_taken(arm3r):
    from ndo_pin.models.loading import bundled_urdf_path

    assert ndo_pin.NonlinearDisturbanceObserver("arm3r").model.nv == 3
    assert ndo_pin.MomentumObserver(bundled_urdf_path()).model.nv == 3
    assert ndo_pin.estimate_wrench("arm3r", Z3, Z3).frame == "tip"
    np.testing.assert_allclose(
        dynamics.gravity("arm3r", Z3), dynamics.gravity(arm3r, Z3), rtol=0, atol=1e-12
    )
    assert ndo_pin.certify("arm3r", n_samples=4, n_refine=0).stable
    with pytest.raises(ndo_pin.UnknownRobotError, match="got 'arm3'"):
        ndo_pin.NonlinearDisturbanceObserver("arm3")


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"dq_max": "abc"}, r"dq_max as numbers \(real: not complex, strings"),
        ({"dq_max": HUGE}, "dq_max within the float range"),
        ({"dq_max": [1j, 1, 1]}, "not complex"),
        ({"margin": None}, "margin as a real number, got None"),
        ({"margin": HUGE}, "margin within the float range"),
        ({"n_samples": "16"}, "n_samples as an integer >= 1, got '16'"),
        ({"n_samples": 16.0}, "n_samples as an integer"),
        ({"seed": -1}, "seed as an integer >= 0, got -1"),
        ({"n_refine": -1}, "n_refine as an integer >= 0, got -1"),
        ({"max_vertex_dof": 0}, "max_vertex_dof as an integer >= 1"),
    ],
)
def test_certify_arguments(arm3r, kwargs, match):
    with pytest.raises(InvalidInputError, match=match):
        ndo_pin.certify(arm3r, **kwargs)


@pytest.mark.parametrize(
    ("gain", "match"), [(1e308 * np.eye(3), "magnitude <= 1e"), (HUGE, "positive finite")]
)
def test_certify_gain_overflow_is_a_gain_error(arm3r, gain, match):
    with pytest.raises(GainError, match=match):
        ndo_pin.certify(arm3r, gain=gain)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"tau_ext": [HUGE, 0, 0]}, "tau_ext within the float range"),
        ({"tau_ext": np.array([1j, 0, 0])}, "tau_ext as 3 numbers"),
        ({"q": np.zeros(3, dtype=complex)}, "q as 3 numbers"),
        ({"damping": 1e300}, r"damping >= 0 \(at most 1e\+100\), got 1e\+300"),
        ({"damping": HUGE}, "damping .* within the float range"),
        ({"rcond": "0.1"}, "rcond as a real number"),
        ({"frame": True}, "frame name or integer id, got True"),
        ({"force_only": "yes"}, "force_only as True or False"),
        ({"data": "data"}, "data as a pinocchio.Data, got str"),
    ],
)
def test_estimate_wrench_arguments(arm3r, kwargs, match):
    arguments = {"model": arm3r, "q": Z3, "tau_ext": Z3, **kwargs}
    with pytest.raises(InvalidInputError, match=match):
        ndo_pin.estimate_wrench(**arguments)


def test_data_of_another_model_is_refused(arm3r):
    other = ndo_pin.load_model("ur5").createData()
    with pytest.raises(InvalidInputError, match="expected data created by this model"):
        ndo_pin.estimate_wrench(arm3r, Z3, Z3, data=other)
    with pytest.raises(InvalidInputError, match=r"4 joints, nv=3.*7 joints, nv=6"):
        dynamics.mass_matrix(arm3r, Z3, data=other)
    mine = arm3r.createData()
    assert ndo_pin.estimate_wrench(arm3r, Z3, Z3, data=mine).rank == 3
    np.testing.assert_array_equal(
        dynamics.mass_matrix(arm3r, Z3, mine), dynamics.mass_matrix(arm3r, Z3)
    )


def test_every_error_here_is_an_ndo_error():
    for error in (InvalidInputError, GainError):
        assert issubclass(error, NdoError)


def test_gain_tools_take_what_load_model_takes(arm3r):
    from ndo_pin.gain.bandwidth import bandwidth

    by_name = bandwidth("arm3r", 50.0, np.zeros(3))
    np.testing.assert_allclose(
        by_name.poles, bandwidth(arm3r, 50.0, np.zeros(3)).poles, rtol=0, atol=1e-12
    )
    with pytest.raises(InvalidInputError, match="pinocchio.Model, a robot name.*got NoneType"):
        bandwidth(None, 50.0, np.zeros(3))


def test_a_built_model_with_lower_above_upper_is_refused_where_it_is_taken(arm3r):
    crossed = arm3r.copy()
    crossed.lowerPositionLimit = np.array([-1.0, 2.0, -1.0])
    crossed.upperPositionLimit = np.array([1.0, -2.0, 1.0])
    for call in (lambda: as_model(crossed), lambda: ndo_pin.certify(crossed, n_samples=4)):
        with pytest.raises(ndo_pin.ModelError, match="joint 'joint2' has lower limit 2.0 above"):
            call()
