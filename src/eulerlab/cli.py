"""The ``eulerlab`` command line: ``eulerlab conventions [SEQ]`` and ``eulerlab demo``."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from rich.console import Console

from . import __version__

__all__ = ["main"]


def _cmd_conventions(args: argparse.Namespace, console: Console) -> int:
    from ._tour import conventions_table

    console.print(conventions_table(args.seq))
    return 0


def _cmd_demo(args: argparse.Namespace, console: Console) -> int:
    from ._tour import run_tour

    run_tour(console)
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser (also used to render ``--help``)."""
    parser = argparse.ArgumentParser(
        prog="eulerlab",
        description="Property-based verification and fitting toolkit for Euler angles.",
    )
    parser.add_argument("--version", action="version", version=f"eulerlab {__version__}")
    parser.add_argument("--debug", action="store_true", help="show tracebacks for errors")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    p = sub.add_parser("conventions", help="list Euler conventions: kind, lock, ranges, counterpart")
    p.add_argument("seq", nargs="*", help="sequences or presets to show (default: all 24 and the presets)")
    p.set_defaults(func=_cmd_conventions)
    p = sub.add_parser("demo", help="a short tour of the core: conventions, a lock case, the notes' examples")
    p.set_defaults(func=_cmd_demo)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns the exit status (0 success, 2 usage error)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    console = Console()
    try:
        return int(args.func(args, console))
    except ValueError as exc:  # user errors: one clear line, no traceback
        if args.debug:
            raise
        console.print(f"[bold red]error:[/] {exc}", highlight=False)
        return 2


if __name__ == "__main__":
    sys.exit(main())
