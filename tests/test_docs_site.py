"""The reference site builds with ``mkdocs build --strict`` (broken links and anchors fail),
every page of docs/ is in its nav, and its API pages document every public name.

Needs the ``docs`` extra (``pip install ".[docs]"``, as ``.ci/run`` does); skipped without it.
"""

from __future__ import annotations

import importlib
import re
import subprocess
import sys

import pytest
from _pages import DOCS, ROOT, page, section

API = {  # module: its API page under docs/api/
    "ndo_pin": "index",
    "ndo_pin.live": "live",
    "ndo_pin.sim": "sim",
    "ndo_pin.viz": "viz",
    "ndo_pin.study": "study",
}


def _nav() -> set[str]:
    text = (ROOT / "mkdocs.yml").read_text(encoding="utf-8")
    nav = text[text.index("\nnav:") :]
    return set(re.findall(r"^\s*- (?:[^:\n]+: )?([\w/.-]+\.md)\s*$", nav, re.M))


def test_every_page_is_in_the_nav_and_the_nav_has_no_missing_page():
    pages = {p.relative_to(DOCS).as_posix() for p in DOCS.rglob("*.md")}
    assert pages == _nav()


def test_the_readme_says_how_to_build_the_site_and_ci_builds_it():
    site = section("README", "## The reference site")
    for command in ('pip install ".[docs]"', "mkdocs build --strict", "mkdocs serve"):
        assert command in site, command
    assert "mkdocs build --strict" in (ROOT / ".ci" / "run").read_text(encoding="utf-8")


def test_the_readme_is_a_tour_of_at_most_400_lines():
    lines = page("README").splitlines()
    assert len(lines) <= 400, f"README.md has {len(lines)} lines; move reference text to docs/"
    headings = [line for line in lines if line.startswith("## ")]
    tour = ["## Install", "## Tests", "## Main job", "## A five-minute tour", "## Your robot's log",
            "## On a live robot", "## Where to read more"]  # fmt: skip
    assert [h for h in headings if h in tour] == tour, headings
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    assert (
        'pip install ".[test]"' in section("README", "## Install") and 'pip install ".[test]"' in ci
    )
    assert "```bash\npytest\n```" in section("README", "## Tests") and "\npytest " in ci


def test_api_pages_cover_every_public_name():
    for module, name in API.items():
        text = page(f"api/{name}")
        assert f"::: {module}\n" in text, (module, name)


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    pytest.importorskip("mkdocs", reason='the docs extra: pip install ".[docs]"')
    pytest.importorskip("mkdocstrings_handlers.python", reason='pip install ".[docs]"')
    out = tmp_path_factory.mktemp("site")
    done = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(out)],
        cwd=ROOT, capture_output=True, text=True, timeout=300,
        env={**__import__("os").environ, "NO_MKDOCS_2_WARNING": "1"},
    )  # fmt: skip
    warnings = [line for line in done.stderr.splitlines() if "WARNING" in line]
    assert done.returncode == 0 and not warnings, done.stderr[-3000:]
    return out


def test_the_site_builds_strict_and_documents_every_exported_name(site):
    for module, name in API.items():
        html = (site / "api" / ("" if name == "index" else name) / "index.html").read_text()
        assert not re.search(r":(func|meth|class|data|attr):<code>", html)  # the hook drops roles
        anchors = set(re.findall(r'id="([\w.]+)"', html))
        documented = {anchor.rsplit(".", 1)[-1] for anchor in anchors if "." in anchor}
        exported = importlib.import_module(module).__all__
        subpackages = {m.rsplit(".", 1)[-1] for m in API if m.startswith(module + ".")}
        missing = sorted(set(exported) - documented - subpackages)
        assert missing == [], f"{module}: not on docs/api/{name}.md: {missing}"


@pytest.mark.parametrize(
    ("heading", "source"),
    [("## Which observer", "observers"), ("## Arms that measure current (UR, xArm)", "current")],
)
def test_the_readme_quotes_its_numbers_from_the_pages_whose_tests_assert_them(heading, source):
    """Each table row and printed number of these README sections stands on its docs page."""
    readme, text = section("README", heading), page(source)
    rows = [line for line in readme.splitlines() if line.startswith("| ") and "---" not in line]
    for row in rows[1:]:  # the header row names the observers only
        assert row in text, row
    for quoted in re.findall(r"`(payload at [^`]+)`", readme):
        assert " ".join(quoted.split()) in text, quoted
    for number in re.findall(r"\d+\.\d{3,}", readme):
        assert number in text, number
