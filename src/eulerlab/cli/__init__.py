"""The ``eulerlab`` command line.

Validate: ``check``, ``matrix``, ``adapters``; fit: ``fit``, ``posterior``; explore: ``explore``,
``conventions``; and ``demo``. Exit status (docs/cli.md): 0 clean; 1 findings (a property failed:
``check``; a cell could not be run: ``matrix``; a row flagged or not converged: ``fit``; the chain did not converge:
``posterior``; a row fits no convention: ``identify``); 2 a usage error (one line on stderr naming the
bad value; ``--debug`` shows the traceback); 3 incomplete (no failure found, but inputs were not run:
the target's worker died too often); 130 interrupted (Ctrl-C, or SIGTERM: 143). An option that names
a file to write takes ``-`` for standard output (the messages then go to stderr). Options are never
abbreviated; a mistyped one is named with the closest.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from rich.console import Console
from rich.text import Text

from .. import __version__
from .._text import printable
from ..io import names_stdout
from ..targets import Terminated, terminate_on_sigterm
from . import _check, _explore, _fit, _identify
from ._parser import Parser

__all__ = ["build_parser", "main"]

#: the options (argparse dests) of any command that name a file to write
_OUTPUT_OPTIONS = ("json", "markdown", "html", "plot", "out")
_DESCRIPTION = "Property-based verification and fitting toolkit for Euler angles."
_EPILOG = ("Validate an implementation: eulerlab check TARGET. Fit sensor data: eulerlab fit FILE --seq SEQ. "
           "Explore the lock: eulerlab explore / eulerlab posterior. A tour with an HTML report: eulerlab demo. "
           "'eulerlab COMMAND --help' shows a command's options.")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser (also used to render ``--help``). Each command's one-line summary in
    ``eulerlab --help`` is also the description of its own ``--help``."""
    parser = Parser(prog="eulerlab", description=_DESCRIPTION, epilog=_EPILOG)
    parser.add_argument("--version", action="version", version=f"eulerlab {__version__}")
    parser.add_argument("--debug", action="store_true", help="show tracebacks for errors")
    common = Parser(add_help=False)
    common.add_argument("--debug", action="store_true", default=argparse.SUPPRESS, help="show tracebacks for errors")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    def command(name: str, text: str) -> argparse.ArgumentParser:  # every command also takes --debug
        return sub.add_parser(name, help=text, description=text[0].upper() + text[1:] + ".", parents=[common],
                              command=True)

    for module in (_check, _fit, _identify, _explore):
        module.add_commands(command)
    return parser


def main(argv: Sequence[str] | None = None, *, console: Console | None = None) -> int:
    """Entry point; returns the exit status (0 success, 1 a property failed, 2 usage error,
    3 incomplete, 130 interrupted, 143 terminated). ``console`` receives the output (default:
    stdout, or stderr when a result is written to /dev/stdout); errors go to stderr."""
    parser = build_parser()
    args = parser.parse_args(argv)
    for option in _OUTPUT_OPTIONS:  # "-" is standard output, as for other tools (it was a file named "-")
        if getattr(args, option, None) == "-":
            setattr(args, option, "/dev/stdout")
    if console is None:  # a result written to /dev/stdout stays whole: the messages go to stderr then
        to_stdout = any(names_stdout(getattr(args, option, None)) for option in _OUTPUT_OPTIONS)
        console = Console(stderr=to_stdout)
    errors = Console(stderr=True)
    try:
        with terminate_on_sigterm():  # as Ctrl-C: workers ended with their process groups, temp files removed
            return int(args.func(args, console))
    except Terminated as exc:
        return exc.code if isinstance(exc.code, int) else 143
    except (ValueError, OSError) as exc:  # user errors: one clear line, no traceback
        if args.debug:
            raise
        message = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        if isinstance(exc, OSError) and exc.filename is not None and str(exc.filename) not in message:
            message += f": {exc.filename}"
        # the message holds user text (file names, targets): print it as is, never as markup
        errors.print(Text.assemble(("error:", "bold red"), " ", printable(message)), highlight=False, soft_wrap=True)
        return 2
    except KeyboardInterrupt:
        errors.print(Text("interrupted"))
        return 130


if __name__ == "__main__":
    sys.exit(main())
