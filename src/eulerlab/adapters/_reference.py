"""eulerlab's own compose/decompose as an implementation under test (it must pass everything)."""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

from .. import _rotations
from ..conventions import convention
from ..targets import BatchedAdapter


@dataclass(frozen=True)
class EulerlabAdapter(BatchedAdapter):
    """Checks all 24 three-axis sequences by default, and accepts any valid sequence."""

    def for_seq(self, seq: str) -> Any:
        return replace(self, convention=convention(seq).seq)

    def compose(self, angles: Any) -> Any:
        return _rotations.compose(angles, self.convention)

    def decompose(self, matrix: Any) -> Any:
        return _rotations.decompose(matrix, self.convention)


ADAPTER = EulerlabAdapter()
