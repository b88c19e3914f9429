"""The code blocks of the docs pages run, as a reader would paste them (``tests/_pages.py``
states the convention: a page's ```python blocks run in order in one namespace and an empty
folder, unless an HTML comment above the fence says ``not run: REASON`` or ``run by
tests/test_x.py``)."""

from __future__ import annotations

import pytest
from _pages import DOCS, ROOT, blocks, docs_pages, page

PAGES = [p for p in docs_pages() if any(b.kind == "python" and not b.mark for b in
                                         blocks(p.read_text(encoding="utf-8")))]  # fmt: skip


def _name(path) -> str:
    return path.relative_to(DOCS).with_suffix("").as_posix()


def test_every_mark_names_a_reason_or_a_test_that_reads_the_page():
    for path in [ROOT / "README.md", *docs_pages()]:
        name = "README" if path.name == "README.md" else _name(path)
        for block in blocks(path.read_text(encoding="utf-8")):
            if block.runner:
                runner = ROOT / block.runner
                assert runner.is_file(), f"{path.name}:{block.line}: no {block.runner}"
                text = runner.read_text(encoding="utf-8")
                assert f'"{name}"' in text, f"{block.runner} does not read {name!r}"
            elif block.mark:
                assert len(block.mark) > len("not run: ") + 5, f"{path.name}:{block.line}"


def test_every_readme_python_block_is_run_by_a_test():
    unrun = [b.line for b in blocks(page("README")) if b.kind == "python" and not b.runner]
    assert unrun == [], f"README.md python blocks at lines {unrun} are run by no test"


@pytest.mark.parametrize("path", PAGES, ids=_name)
def test_the_page_s_python_blocks_run(path, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    namespace: dict = {"__name__": "__docs__"}
    for block in blocks(path.read_text(encoding="utf-8")):
        if block.kind == "python" and not block.mark:
            exec(compile(block.code, f"{path.name}:{block.line}", "exec"), namespace)
    capsys.readouterr()
