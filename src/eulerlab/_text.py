"""Text that came from a user or a target, made safe for the medium it is shown in.

Everything an implementation under test says (its error messages, the repr of what it returned,
its name and description) and everything a user typed (file names, target specs) is data, never
instructions to the terminal or the renderer:

- :func:`printable` for terminals (and any plain-text line): control characters (C0 with tab and
  newline, DEL, C1, hence ESC and BEL), the bidirectional overrides and isolates (U+202A-U+202E,
  U+2066-U+2069) and the other invisible direction marks are shown as visible escapes, as
  ``repr`` writes them (``\\x1b``, ``\\n``, ``\\u202e``), so no escape sequence reaches the
  terminal and no text is reordered on screen;
- :func:`markdown_cell` for Markdown (a table cell, a heading, a list item or a paragraph): the
  above, then HTML (``<``, ``>``, ``&``) as entities and Markdown's own syntax (``|``, backticks,
  ``[``/``]``, ``!``, ``*``, ``_``, ``~``, ``\\``) backslash-escaped, so the text can neither
  inject HTML, links or images nor break a table row;
- :func:`markdown_code` for a code span (``x`` shown as code, whatever backticks it holds).

JSON is data: it keeps the exact original text (its own escaping is enough).
"""

from __future__ import annotations

import html
import re

__all__ = ["markdown_cell", "markdown_code", "printable"]

#: bidirectional formatting: LRM, RLM, ALM, the embeddings and overrides, the isolates
_BIDI = "\u200e\u200f\u061c\u202a\u202b\u202c\u202d\u202e\u2066\u2067\u2068\u2069"
_SHORT = {"\t": "\\t", "\n": "\\n", "\r": "\\r"}


def _escape(ch: str) -> str:
    if ch in _SHORT:
        return _SHORT[ch]
    code = ord(ch)
    return f"\\x{code:02x}" if code <= 0xFF else f"\\u{code:04x}"


_UNSAFE_LINE = re.compile(f"[\x00-\x1f\x7f-\x9f{_BIDI}]")
_UNSAFE_BLOCK = re.compile(f"[\x00-\x08\x0b-\x1f\x7f-\x9f{_BIDI}]")  # keeps tab and newline


def printable(text: object, *, single_line: bool = True) -> str:
    """``str(text)`` with every control character (tab and newline too, unless ``single_line`` is
    False), DEL, C1 character and bidirectional override, isolate or mark replaced by a visible
    escape (``\\x1b``, ``\\n``, ``\\u202e``); everything else as it is."""
    pattern = _UNSAFE_LINE if single_line else _UNSAFE_BLOCK
    return pattern.sub(lambda m: _escape(m.group()), str(text))


_MARKDOWN_SPECIAL = re.compile(r"([\\`|\[\]!*_~])")


def markdown_cell(text: object) -> str:
    """``text`` as inert Markdown on one line: :func:`printable` (newlines as ``\\n``), HTML as
    entities and Markdown syntax backslash-escaped (see the module docstring): safe in a table
    cell, a heading, a list item or a paragraph."""
    safe = printable(text)
    safe = _MARKDOWN_SPECIAL.sub(r"\\\1", safe)
    return html.escape(safe, quote=False)


def markdown_code(text: object) -> str:
    """``text`` as a Markdown code span (:func:`printable` first): fenced by one backtick more
    than the longest run of backticks in it, padded with spaces where it starts or ends with one.
    Code spans show HTML as text, so ``<`` needs no entity there; a ``|`` is escaped, as GFM
    tables would split on it even inside a code span."""
    safe = printable(text).replace("|", "\\|")
    runs = [len(m) for m in re.findall(r"`+", safe)]
    fence = "`" * (max(runs, default=0) + 1)
    pad = " " if safe.startswith("`") or safe.endswith("`") or not safe.strip() else ""
    return f"{fence}{pad}{safe}{pad}{fence}"
