"""MkDocs hook (mkdocs.yml ``hooks``): eulerlab's docstrings name code with Sphinx roles
(``:func:`compose```); mkdocstrings renders the role's text as written, so the page would show
":func:" before the name. This drops the role and the ``~`` that shortens a dotted name."""

from __future__ import annotations

import re
from typing import Any

_ROLE = re.compile(r":(?:func|mod|class|meth|data|attr|exc|obj|const):(<code>)~?")


def on_page_content(html: str, **kwargs: Any) -> str:
    return _ROLE.sub(r"\1", html)
