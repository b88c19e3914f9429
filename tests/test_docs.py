"""Docs that point somewhere: every cited docs/ file exists, and what docs/math.md cites exists.

``docs/math.md`` names test files, tests (``file::test``), modules and functions; each must be
in the repository, so the derivation cannot silently lose the check it leans on.
"""

from __future__ import annotations

import importlib
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MATH = ROOT / "docs" / "math.md"


def _sources():
    for folder in ("ndo_pin", "tests", "notebooks", "tools"):
        yield from (ROOT / folder).rglob("*.py")
    yield ROOT / "README.md"
    yield from (ROOT / "docs").rglob("*.md")


def test_every_cited_doc_exists():
    cited = {m for p in _sources() for m in re.findall(r"docs/[\w/.-]+\.md", p.read_text())}
    assert "docs/math.md" in cited
    missing = sorted(c for c in cited if not (ROOT / c).is_file())
    assert not missing, f"cited but missing: {missing}"


def test_nobody_cites_the_notes_outside_the_repository():
    outside, bare = "shared" + "/notes", "``" + "math.md``"  # split: this file is scanned too
    for path in _sources():
        text = path.read_text()
        assert outside not in text and bare not in text, path


def test_what_math_md_cites_exists():
    text = MATH.read_text()
    files = set(re.findall(r"`((?:tests|ndo_pin|docs)/[\w/.]+?\.\w+)(?:::(\w+))?`", text))
    tests = set(re.findall(r"`(test_\w+)`", text))
    assert files and tests
    for path, function in files:
        assert (ROOT / path).is_file(), path
        if function:
            assert f"def {function}(" in (ROOT / path).read_text(), (path, function)
    every_test = "".join(p.read_text() for p in (ROOT / "tests").glob("test_*.py"))
    for name in tests:
        assert f"def {name}(" in every_test, name
    for dotted in re.findall(r"`(ndo_pin(?:\.\w+)+)`", text):
        module, _, attribute = dotted.rpartition(".")
        try:
            importlib.import_module(dotted)
        except ModuleNotFoundError:
            assert hasattr(importlib.import_module(module), attribute), dotted
