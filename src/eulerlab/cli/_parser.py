"""The command line's argument parser: argparse without two of its traps.

* No abbreviations: argparse takes any unique prefix of an option (``--deg`` for ``--degrees``), so
  an option added later could change what an old command line means.
* A mistyped option is named first, with the closest real ones: argparse reported a missing
  required option instead (``eulerlab fit m.csv --sqe ZYX`` said "--seq is required") and named
  an unknown one without a hint. This runs only once argparse has refused a command line, so it
  never changes what a valid one means.
"""

from __future__ import annotations

import argparse
import difflib
import re
import sys
from collections.abc import Sequence
from typing import Any, NoReturn

__all__ = ["Parser"]

#: an option string as a help text shows it: `--seq`, `-o`
_OPTION = re.compile(r"(?<![\w-])(--?[A-Za-z][\w-]*)")
_UNRECOGNIZED = "unrecognized arguments: "


class Parser(argparse.ArgumentParser):
    """:class:`argparse.ArgumentParser` with ``allow_abbrev=False`` and errors that name a mistyped
    option (see the module docstring). The parsers of its sub-commands are of this class too; pass
    ``command=True`` to them, so that each refuses the words it does not know itself and names them
    against its own options."""

    def __init__(self, *args: Any, command: bool = False, **kwargs: Any) -> None:
        kwargs.setdefault("allow_abbrev", False)
        super().__init__(*args, **kwargs)
        self.command = command
        self.words: list[str] = []

    def parse_known_args(self, args: Sequence[str] | None = None,  # type: ignore[override]
                         namespace: argparse.Namespace | None = None) -> tuple[argparse.Namespace, list[str]]:
        self.words = list(sys.argv[1:] if args is None else args)
        parsed, extras = super().parse_known_args(self.words, namespace)
        if self.command and extras:
            self.error(_UNRECOGNIZED + " ".join(extras))
        return parsed, extras

    def error(self, message: str) -> NoReturn:
        """Exit 2 with the usage and ``message``, or with the mistyped options named first."""
        if message.startswith(_UNRECOGNIZED):
            words = message[len(_UNRECOGNIZED):].split()
        else:  # e.g. a required option missing: a mistyped one may be why
            words = self.words if self.command else []
        known = sorted({o for o in _OPTION.findall(self.format_help()) if o.startswith("--")})
        unknown = []
        for word in words:
            if word == "--":
                break
            name = word.split("=", 1)[0]
            if name.startswith("--") and name not in known and name not in unknown:
                unknown.append(name)
        if unknown:
            named = []
            for name in unknown:
                close = difflib.get_close_matches(name, known, n=2, cutoff=0.6)
                named.append(name + (f" (did you mean {' or '.join(close)}?)" if close else ""))
            message = f"unknown option{'s' if len(named) > 1 else ''} {', '.join(named)}"
        super().error(message)
