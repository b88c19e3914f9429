"""Notebooks are jupytext pairs in sync, with outputs stripped (pytest --nbmake runs them)."""

from __future__ import annotations

import ast
from pathlib import Path

import jupytext
import pytest

NOTEBOOKS = Path(__file__).resolve().parents[1] / "notebooks"
SCRIPTS = sorted(NOTEBOOKS.glob("*.py"))


def test_there_are_notebooks():
    assert SCRIPTS, "expected jupytext notebooks in notebooks/"


@pytest.mark.parametrize("script", SCRIPTS, ids=lambda p: p.stem)
def test_pair_in_sync_and_stripped(script):
    ipynb = script.with_suffix(".ipynb")
    assert ipynb.is_file(), f"{ipynb.name} is missing: run jupytext --to ipynb {script.name}"
    paired, text = jupytext.read(ipynb), jupytext.read(script)
    assert [(c.cell_type, c.source.strip()) for c in paired.cells] == [
        (c.cell_type, c.source.strip()) for c in text.cells
    ], f"{ipynb.name} differs from {script.name}: run jupytext --sync"
    for cell in paired.cells:
        if cell.cell_type == "code":
            assert not cell.outputs and cell.execution_count is None, "outputs not stripped"


@pytest.mark.parametrize("script", SCRIPTS, ids=lambda p: p.stem)
def test_notebooks_import_the_library_and_define_none(script):
    source = script.read_text()
    assert "import ndo_pin" in source or "from ndo_pin" in source
    assert "\nclass " not in source, "notebooks narrate; library code belongs in ndo_pin/"


@pytest.mark.parametrize("script", SCRIPTS, ids=lambda p: p.stem)
def test_figures_are_shown_as_images(script):
    # ndo_pin's figures are matplotlib Figure objects, not pyplot: Jupyter shows a bare one as
    # the text "<Figure size ...>". A notebook saves it and displays the PNG.
    bare = [
        node.lineno
        for node in ast.walk(ast.parse(script.read_text()))
        if isinstance(node, ast.Call)
        and getattr(node.func, "id", "") == "display"
        and node.args
        and isinstance(node.args[0], ast.Call)
        and getattr(node.args[0].func, "id", getattr(node.args[0].func, "attr", "")).endswith(
            "_figure"
        )
    ]
    assert bare == [], f"{script.name}: display(Image(...)) of a saved PNG, lines {bare}"
