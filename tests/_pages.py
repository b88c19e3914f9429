"""The README and the docs pages as the tests read them: sections by heading, fenced blocks.

A page is ``README.md`` or a file of ``docs/`` (``page("studies")`` is ``docs/studies.md``).
A section runs from its heading to the next heading of the same or a higher level, so a test
that reads "## Benchmarks" keeps reading it when the text moves between pages.

Code blocks of the docs pages (``docs/**/*.md``) run in ``tests/test_docs_blocks.py``: every
```` ```python ```` block of a page runs, in the page's order, in one namespace and in an
empty folder, as a reader would paste them. A block that cannot run there is marked by an
HTML comment on the line just above its fence (invisible on the site):

* ``<!-- not run: REASON -->``: needs a robot, the network, a browser, a person or minutes;
* ``<!-- run by tests/test_x.py -->``: a test runs it and checks what it prints (that file
  must exist and read this page).

Shell blocks (``bash``) are commands; the tests that check their output run them.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import NamedTuple

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
FENCE = re.compile(r"^```(\w*)\n(.*?)^```", re.S | re.M)
MARK = re.compile(r"<!-- (not run: .+?|run by (tests/[\w/]+\.py)) -->\s*$")


class Block(NamedTuple):
    """A fenced block: its language, its text, the line of its fence (1-based), its mark."""

    kind: str
    code: str
    line: int
    mark: str | None
    runner: str | None


def path(name: str) -> Path:
    """``README.md`` for ``"README"``, else ``docs/<name>.md``."""
    return ROOT / "README.md" if name == "README" else DOCS / f"{name}.md"


def page(name: str) -> str:
    """The text of a page (see :func:`path`)."""
    return path(name).read_text(encoding="utf-8")


def section(name: str, heading: str) -> str:
    """The section of page ``name`` whose heading line is ``heading`` (with its #s), up to
    the next heading of the same or a higher level (fenced blocks are skipped over)."""
    text = page(name)
    level = len(heading) - len(heading.lstrip("#"))
    masked = FENCE.sub(lambda m: re.sub(r"[^\n]", " ", m.group(0)), text)  # no '#' in code
    start = re.search(rf"^{re.escape(heading)}[ \t]*$", masked, re.M)
    if start is None:
        raise LookupError(f"{path(name).name} has no heading {heading!r}")
    end = re.compile(rf"^#{{1,{level}}} ", re.M).search(masked, start.end())
    return text[start.start() : end.start() if end else len(text)]


def blocks(text: str) -> list[Block]:
    """The fenced blocks of ``text`` with the mark on the line above each, if any."""
    found = []
    for match in FENCE.finditer(text):
        before = text[: match.start()].rstrip("\n").rsplit("\n", 1)[-1]
        mark = MARK.search(before)
        found.append(
            Block(
                match.group(1),
                match.group(2),
                text.count("\n", 0, match.start()) + 1,
                mark.group(1) if mark else None,
                mark.group(2) if mark else None,
            )
        )
    return found


def fenced(text: str, kind: str) -> list[str]:
    """The texts of the ```kind blocks of ``text``, in order."""
    return [block.code for block in blocks(text) if block.kind == kind]


def docs_pages() -> list[Path]:
    """Every Markdown page of the site."""
    return sorted(DOCS.rglob("*.md"))
