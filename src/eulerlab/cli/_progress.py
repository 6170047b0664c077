"""The progress display of every long-running eulerlab command."""

from __future__ import annotations

from rich.console import Console
from rich.progress import BarColumn, Progress, ProgressColumn, SpinnerColumn, Task, TextColumn, TimeElapsedColumn
from rich.text import Text

from .._text import printable


class _Description(ProgressColumn):
    """The task's description as plain text, 44 columns wide: never markup, and control or bidi
    characters (from a target or file name) as visible escapes (:func:`eulerlab._text.printable`)."""

    def render(self, task: Task) -> Text:
        return Text(f"{printable(task.description):<44}")


def progress_bar(console: Console) -> Progress:
    """A transient rich progress bar: spinner, description, bar, count, elapsed time. Descriptions
    are plain text (they hold target and file names): never interpreted as markup or as terminal
    control sequences."""
    return Progress(SpinnerColumn(), _Description(), BarColumn(), TextColumn("{task.completed}/{task.total}"),
                    TimeElapsedColumn(), console=console, transient=True)
