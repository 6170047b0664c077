"""What a matrix cell's job gives back when it gives back no report."""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["CellFailure"]


@dataclass(frozen=True, kw_only=True)
class CellFailure:
    """A job that did not come back with a report: its worker process died twice, or it raised."""

    reason: str
