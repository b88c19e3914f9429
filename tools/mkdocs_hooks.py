"""MkDocs hooks for the reference site (mkdocs.yml ``hooks:``).

The docstrings name other objects with Sphinx roles (``:func:`load_model```), which
mkdocstrings does not interpret: Markdown renders them as ``:func:<code>load_model</code>``.
The role is dropped so the name reads as code.
"""

from __future__ import annotations

import re

ROLE = re.compile(r":(?:func|meth|class|data|attr|mod|exc|obj):(?=<code>)")


def on_page_content(html: str, **_: object) -> str:
    """The page's HTML with the Sphinx roles before inline code removed."""
    return ROLE.sub("", html)
