"""The layers in the folders: no module imports a module of a higher layer.

Every ``import`` and ``from ... import`` in every module of ``ndo_pin`` is read with ``ast``,
wherever it stands: at the top, inside a function (lazy imports), under ``TYPE_CHECKING``.
A module may import its own unit (e.g. ``ndo_pin.sim.plant`` imports ``ndo_pin.sim.ripple``)
and any unit of a strictly lower rank; two units of the same rank stay independent.

Adding a module or a package: give it a rank in ``RANKS`` (the longest matching prefix
counts, so ``ndo_pin.sim`` covers ``ndo_pin.sim.plant``). A module that matches no entry
fails ``test_every_module_has_a_rank`` with a message saying so.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "ndo_pin"

# Unit (a module, or a package with everything under it) -> rank; higher ranks import lower.
RANKS = {
    # the command line: nothing imports it
    "ndo_pin.__main__": 70,
    "ndo_pin.cli": 60,
    # studies and the reproduction of the paper: combine the floor below
    "ndo_pin.study": 45,  # below reproduction: reproduce's payload sweep runs on its schedulers
    "ndo_pin.reproduction": 50,
    "ndo_pin.demo": 50,
    # built on the simulation
    "ndo_pin.comparison": 40,
    # simulation, drawing, timing of observers
    "ndo_pin.sim": 30,
    "ndo_pin.viz": 30,
    "ndo_pin.live": 33,  # the observer in a robot's loop: uses sim (franky-sim), viz (live page)
    "ndo_pin.bench": 35,  # the benchmark's sections (the engine's uses sim)
    # the public facade: re-exports models, observers, certify, wrench
    "ndo_pin": 25,
    # algorithms on a model
    "ndo_pin.observers": 20,
    "ndo_pin.certify": 21,  # uses the observers' gain matrices and certificate
    "ndo_pin.certificate": 20,  # the certificate's search
    "ndo_pin.gain": 23,  # gain design: uses certify
    "ndo_pin.identification": 20,  # parameters from joint logs
    "ndo_pin.estimation": 22,  # observers run over a joint log
    "ndo_pin.residual": 21,  # payload and contacts from a residual (uses filtering, wrench)
    "ndo_pin.wrench": 20,
    "ndo_pin.contact": 20,  # where the arm was touched: surfaces, localize, the tracker
    # robot logs (may use a model for the joint order); models and rigid-body dynamics
    "ndo_pin.logs": 12,
    "ndo_pin.models": 10,
    "ndo_pin.dynamics": 11,  # takes what models.source accepts
    # leaves: they import only errors (and checks)
    "ndo_pin.friction": 3,
    "ndo_pin.checks": 2,
    "ndo_pin.folders": 2,
    "ndo_pin.solvers": 2,  # Clarabel (direct or through cvxpy), failures and panics as NdoErrors
    "ndo_pin.timing": 2,
    "ndo_pin.errors": 0,
}

# The facade may expose a higher unit as a namespace (``import ndo_pin; ndo_pin.study.…``):
# nothing below that unit imports the facade, so no cycle of layers comes of it.
FACADE_NAMESPACES = {"ndo_pin.live", "ndo_pin.study"}


def module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def unit_of(name: str) -> str | None:
    """The longest prefix of ``name`` in ``RANKS`` (whole dotted parts), if any; ``ndo_pin``
    (the facade) covers only ``ndo_pin/__init__.py``, not every module below it."""
    if name == "ndo_pin":
        return name
    parts = name.split(".")
    for n in range(len(parts), 1, -1):
        prefix = ".".join(parts[:n])
        if prefix in RANKS:
            return prefix
    return None


def imported_modules(name: str, path: Path) -> set[str]:
    """Every ndo_pin module ``name`` imports, wherever the import statement stands."""
    is_package = path.name == "__init__.py"
    found = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:  # relative: resolve against this module's package
                base = name.split(".")
                base = base[: len(base) - node.level + (1 if is_package else 0)]
                source = ".".join([*base, *([node.module] if node.module else [])])
            else:
                source = node.module or ""
            for alias in node.names:
                # ``from ndo_pin import timing`` imports the module ndo_pin.timing
                sub = f"{source}.{alias.name}"
                found.add(sub if sub in MODULES else source)
    return {t for t in found if t == "ndo_pin" or t.startswith("ndo_pin.")}


def test_every_module_has_a_rank():
    missing = [name for name in MODULES if unit_of(name) is None]
    assert not missing, (
        f"modules without a layer: {missing}; add them (or their package) to RANKS in"
        " tests/test_layers.py, above what they import and below what imports them"
    )


def upward_imports() -> list[str]:
    problems = []
    for name, path in MODULES.items():
        unit = unit_of(name)
        if unit is None:
            continue
        for target in sorted(imported_modules(name, path)):
            if name == "ndo_pin" and target in FACADE_NAMESPACES:
                continue
            other = unit_of(target)
            if other is None:
                problems.append(f"{name} imports {target}, which has no rank in RANKS")
            elif other != unit and RANKS[other] >= RANKS[unit]:
                problems.append(
                    f"{name} (layer {RANKS[unit]}) imports {target} (layer {RANKS[other]})"
                )
    return problems


def test_no_module_imports_a_higher_or_sibling_layer():
    problems = upward_imports()
    assert not problems, "imports against the layers:\n" + "\n".join(problems)


@pytest.mark.parametrize(
    ("source", "expected"),
    [
        ("def f():\n    from ndo_pin.reproduction import reproduce\n", {"ndo_pin.reproduction"}),
        (
            "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    import ndo_pin.cli\n",
            {"ndo_pin.cli"},
        ),
        ("from ndo_pin import timing\n", {"ndo_pin.timing"}),
        (
            "from . import plant\nfrom .scenarios import RIPPLE\n",
            {"ndo_pin.sim.plant", "ndo_pin.sim.scenarios"},
        ),
        ("import numpy\n", set()),
    ],
)
def test_the_parser_sees_lazy_typing_and_relative_imports(tmp_path, source, expected):
    path = tmp_path / "x.py"
    path.write_text(source)
    assert imported_modules("ndo_pin.sim.x", path) == expected


def test_an_upward_import_is_reported(tmp_path, monkeypatch):
    bad = tmp_path / "bad.py"
    bad.write_text("def later():\n    from ndo_pin.comparison.figure import comparison_figure\n")
    monkeypatch.setitem(MODULES, "ndo_pin.sim.bad", bad)
    reported = [p for p in upward_imports() if p.startswith("ndo_pin.sim.bad ")]
    assert reported == ["ndo_pin.sim.bad (layer 30) imports ndo_pin.comparison.figure (layer 40)"]
