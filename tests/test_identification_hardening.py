"""Issue 18's identification and payload inputs: each refused with an NdoError naming it.

The reproducers of the issue: a 3 s, 1 kHz multi-sine on arm3r with τ = RNEA(q, q̇, q̈).
"""

from __future__ import annotations

import json
import warnings

import numpy as np
import pytest
from _sines import arm3r_sines

import ndo_pin
from ndo_pin.errors import IdentificationError, InvalidInputError
from ndo_pin.identification import Identification, identify
from ndo_pin.identification.consistency import project, pseudo_inertia
from ndo_pin.models.validation import check_model


@pytest.fixture(scope="module")
def arm():
    model, t, q, dq, tau, names = arm3r_sines()

    def log(torque=tau, length=None):
        return ndo_pin.JointLog.from_arrays(
            t[:length], q[:length], torque[:length], dq[:length], names
        )

    return model, log, tau


@pytest.fixture(scope="module")
def saved(arm, tmp_path_factory):
    _, log, _ = arm
    path = tmp_path_factory.mktemp("ident") / "arm3r.json"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        identify("arm3r", log(), velocity_scale=0.01).save(path)
    return path


def test_a_solver_panic_is_an_identification_error(arm, monkeypatch):
    import cvxpy

    _, log, tau = arm
    # torques x 1e200 made Clarabel panic; they are refused before the solve now
    # (tests/test_bad_input_left.py), so the panic is raised where Clarabel would raise it
    PanicException = type("PanicException", (BaseException,), {})

    def panics(*args, **kwargs):
        raise PanicException("Eigval error: Eigen(1)")

    monkeypatch.setattr(cvxpy.Problem, "solve", panics)
    with pytest.raises(IdentificationError, match="the consistency SDP failed: Clarabel panicked"):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            identify("arm3r", log(tau), velocity_scale=0.01)


def test_every_returned_model_passes_check_model(arm):
    _, log, tau = arm
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        found = identify("arm3r", log(-tau), velocity_scale=0.01)
    check_model(found.model)  # raises on negative principal moments
    for i in range(1, found.model.njoints):
        J = pseudo_inertia(found.model.inertias[i].toDynamicParameters())
        assert np.linalg.eigvalsh(J).min() > 0.0


def test_projection_lifts_a_body_that_misses_the_bound_by_the_solver_tolerance():
    # a 1 kg body whose inertia has a principal moment of −6e-9 kg·m² (the symptom)
    theta = np.array([1.0, 0, 0, 0, 0.01, 0, 0.01, 0, 0, -6e-9])
    assert np.linalg.eigvalsh(pseudo_inertia(theta)).min() < 0
    fixed = project(theta, 1)
    assert np.linalg.eigvalsh(pseudo_inertia(fixed)).min() >= 1e-9 * (1 - 1e-6)
    np.testing.assert_allclose(fixed[:9], theta[:9], atol=1e-8)


def test_a_tiny_cutoff_is_refused(arm):
    model, log, tau = arm
    with pytest.raises(InvalidInputError, match=r"expected a cut-off of at least 1.33 Hz"):
        identify("arm3r", log(), cutoff=1e-6, velocity_scale=0.01)
    with pytest.raises(InvalidInputError, match=r"expected a cut-off of at least 1.33 Hz"):
        ndo_pin.estimate_payload(model, log(), np.zeros_like(tau), "tip", cutoff=1e-6)


def _edited(saved, tmp_path, edit):
    data = json.loads(saved.read_text())
    edit(data)
    path = tmp_path / "edited.json"
    path.write_text(json.dumps(data))
    return path


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda d: d.pop("armature"), r"expected the keys .* missing \['armature'\]"),
        (lambda d: d["bodies"].pop(), r"expected 'bodies' as 3 entries \(one per joint\), got 2"),
        (
            lambda d: d["bodies"][1]["dynamic_parameters"].__setitem__(0, -2.0),
            r"physical body in the 'bodies' entry of joint 'joint2' .* mass -2 kg",
        ),
        (
            lambda d: d["armature"].__setitem__(2, -0.1),
            r"expected 'armature' >= 0 \[kg·m²\] per joint",
        ),
        (
            lambda d: d["bodies"][0]["dynamic_parameters"].__setitem__(4, float("nan")),
            r"joint 'joint1': 'dynamic_parameters' as 10 finite numbers",
        ),
        (
            lambda d: d["parameters"].__setitem__(next(iter(d["parameters"])), float("nan")),
            r"expected 'parameters' as \d+ finite numbers",
        ),
    ],
)
def test_load_refuses_what_is_not_a_physical_identification(saved, tmp_path, edit, message):
    Identification.load(saved, "arm3r")  # the file as written loads
    with pytest.raises(InvalidInputError, match=message):
        Identification.load(_edited(saved, tmp_path, edit), "arm3r")


@pytest.mark.parametrize(
    ("settings", "message"),
    [
        ({"delay": 1e9}, r"expected a delay in \[0, 0.7498\] s"),
        ({"frame": None}, r"expected frame as the name of a frame of the model, got None"),
        ({"start": "a"}, r"expected start \[s\] as a real number, got 'a'"),
        ({"end": float("nan")}, r"expected a finite end \[s\]"),
        ({"rcond": "a"}, r"expected rcond as a real number, got 'a'"),
        ({"rcond": 2.0}, r"expected rcond in \(0, 1\), got 2.0"),
        ({"baseline": 5}, r"expected baseline as a pair \(unloaded JointLog, its f_hat\), got int"),
        ({"baseline": ("log",)}, r"expected baseline as a pair .* got tuple of 1"),
        ({"baseline": ("log", None)}, r"expected baseline\[0\] as the unloaded run's JointLog"),
    ],
)
def test_payload_settings_are_named_when_refused(arm, settings, message):
    model, log, tau = arm
    frame = settings.pop("frame", "tip")
    with pytest.raises(InvalidInputError, match=message):
        ndo_pin.estimate_payload(model, log(), np.zeros_like(tau), frame, **settings)


def test_payload_refuses_a_baseline_it_would_extrapolate(arm):
    model, log, tau = arm
    short = log(length=10 + 10)
    with pytest.raises(InvalidInputError, match=r"baseline\[1\]: expected f_hat .* \(20, 3\)"):
        ndo_pin.estimate_payload(
            model, log(), np.zeros_like(tau), "tip", baseline=(short, np.zeros((3, 3)))
        )
    with pytest.raises(InvalidInputError, match=r"expected baseline to cover at least half of"):
        ndo_pin.estimate_payload(
            model, log(), np.zeros_like(tau), "tip", baseline=(short, np.zeros((20, 3)))
        )
