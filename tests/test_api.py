"""The public API: every exported name imports, ``__all__`` is sorted, the version is set."""

from __future__ import annotations

import importlib
import re

import ndo_pin


def test_all_is_sorted_and_every_name_imports():
    assert list(ndo_pin.__all__) == sorted(ndo_pin.__all__)
    for name in ndo_pin.__all__:
        assert getattr(ndo_pin, name) is not None, name
    namespace: dict = {}
    exec("from ndo_pin import *", namespace)
    assert set(ndo_pin.__all__) <= set(namespace)


def test_version():
    assert re.fullmatch(r"\d+\.\d+\.\d+", ndo_pin.__version__)


def test_brief_api_names():
    model = ndo_pin.load_model("arm3r")
    obs = ndo_pin.NonlinearDisturbanceObserver(model, gain=50.0)
    assert obs.update([0, 0, 0], [0, 0, 0], [0, 0, 0], 1e-3).shape == (3,)
    cert = ndo_pin.certify(model, gain=50.0, dq_max=[1, 1, 1])
    assert cert.stable and cert.c_min > 0


def test_errors_share_one_base():
    errors = importlib.import_module("ndo_pin.errors")
    for name in errors.__all__:
        cls = getattr(errors, name)
        # The one warning class is a UserWarning (so warnings filters apply), not an error.
        base = UserWarning if issubclass(cls, Warning) else ndo_pin.NdoError
        assert issubclass(cls, base)


def test_py_typed_is_shipped():
    from importlib import resources

    assert (resources.files("ndo_pin") / "py.typed").is_file()
