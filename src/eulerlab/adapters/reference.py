"""eulerlab's own compose/decompose as an implementation under test (it must pass everything)."""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

from .. import rotations
from ..conventions import convention
from ._base import BatchedAdapter


@dataclass(frozen=True)
class EulerlabAdapter(BatchedAdapter):
    """Checks all 24 three-axis sequences by default, and accepts any valid sequence."""

    def for_seq(self, seq: str) -> Any:
        return replace(self, convention=convention(seq).seq)

    def compose(self, angles: Any) -> Any:
        return rotations.compose(angles, self.convention)

    def decompose(self, matrix: Any) -> Any:
        return rotations.decompose(matrix, self.convention)


ADAPTER = EulerlabAdapter()
