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
    assert ndo_pin.__version__ == "0.2.0"


def test_study_is_reachable_from_the_facade_alone():
    import subprocess
    import sys

    # A fresh interpreter: in this one another test may already have imported ndo_pin.study.
    code = "import ndo_pin; print(type(ndo_pin.study.preset('arm3r')).__name__)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "StudySpec"
    assert "study" in ndo_pin.__all__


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


# -- documentation that cannot drift from the code -----------------------------------------
def _documented(doc: str, section: str) -> list[str] | None:
    """Names listed in a Google-style section ("Args", "Attributes"), in order."""
    import inspect as _inspect

    doc = _inspect.cleandoc(doc)
    match = re.search(rf"^{section}:\n(.*?)(?=^\S|\Z)", doc + "\n", re.S | re.M)
    if match is None:
        return None
    lines = [line for line in match.group(1).splitlines() if line.strip()]
    indent = min(len(line) - len(line.lstrip()) for line in lines)
    names = []
    for line in lines:
        if len(line) - len(line.lstrip()) == indent:
            head = re.match(r"\s*\**([\w, *]+?)(?: \(.*?\))?:", line)
            assert head, f"cannot read the entry {line.strip()!r} of {section}"
            names += [n.strip().lstrip("*") for n in head.group(1).split(",")]
    return names


def _exported():
    import inspect

    for name in ndo_pin.__all__:
        obj = getattr(ndo_pin, name)
        if inspect.isclass(obj) and issubclass(obj, BaseException | Warning):
            continue
        yield name, obj


def test_every_exported_name_is_documented():
    import inspect

    for name, obj in _exported():
        if inspect.isclass(obj) or inspect.isfunction(obj) or inspect.ismodule(obj):
            assert (obj.__doc__ or "").strip(), f"ndo_pin.{name} has no docstring"


def test_documented_arguments_and_fields_are_the_real_ones():
    import dataclasses
    import inspect

    for name, obj in _exported():
        if inspect.ismodule(obj):
            continue
        doc = obj.__doc__ or ""
        fields = None
        if dataclasses.is_dataclass(obj):
            fields = [f.name for f in dataclasses.fields(obj)]
        elif inspect.isclass(obj) and hasattr(obj, "_fields"):  # NamedTuple
            fields = list(obj._fields)
        if fields is not None:  # fields documented as Attributes (or as Args of the constructor)
            listed = _documented(doc, "Attributes") or _documented(doc, "Args")
            assert listed == fields, f"ndo_pin.{name}: documents {listed}, fields {fields}"
            continue
        signature = inspect.signature(obj)
        params = [
            p.name
            for p in signature.parameters.values()
            if p.name not in ("self", "cls") and p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)
        ]
        listed = _documented(doc, "Args")
        if params:
            assert listed == params, f"ndo_pin.{name}{signature}: Args lists {listed}"


def test_readme_calls_match_the_signatures():
    """Every ``name(a, b, ...)`` the README and the docs pages show for an exported callable
    (or ``update``) uses its parameters: a bare name at position i is parameter i,
    ``key=...`` a parameter."""
    import inspect

    from _pages import ROOT, docs_pages

    pages = [ROOT / "README.md", *docs_pages()]
    readme = "\n".join(p.read_text(encoding="utf-8") for p in pages)
    callables = {name: obj for name, obj in _exported() if callable(obj)}
    callables["update"] = ndo_pin.NonlinearDisturbanceObserver.update
    checked = set()
    for name, inside in re.findall(r"`(\w+)\(([^`()]*)\)`", readme):
        if name not in callables:
            continue
        params = [p for p in inspect.signature(callables[name]).parameters if p != "self"]
        for i, argument in enumerate(a.strip() for a in inside.split(",") if a.strip()):
            key = argument.split("=")[0].strip()
            if "=" in argument:
                assert key in params, f"README shows {name}({inside}), code has {params}"
            elif key.isidentifier():
                assert i < len(params) and params[i] == key, (
                    f"README shows {name}({inside}), code has {params}"
                )
        checked.add(name)
    expected = {"certify", "estimate_wrench", "update", "NonlinearDisturbanceObserver"}
    assert expected <= checked, checked
