"""The progress display of every long-running eulerlab command."""

from __future__ import annotations

from rich.console import Console
from rich.progress import BarColumn, Progress, SpinnerColumn, TextColumn, TimeElapsedColumn


def progress_bar(console: Console) -> Progress:
    """A transient rich progress bar: spinner, description, bar, count, elapsed time. Descriptions
    are plain text (they hold target and file names): never interpreted as markup."""
    return Progress(SpinnerColumn(), TextColumn("{task.description:<44}", markup=False), BarColumn(),
                    TextColumn("{task.completed}/{task.total}"), TimeElapsedColumn(), console=console,
                    transient=True)
