"""eulerlab's own compose/decompose as an implementation under test (it must pass everything)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from .. import rotations
from ._base import BatchedAdapter


@dataclass(frozen=True)
class EulerlabAdapter(BatchedAdapter):
    def compose(self, angles: Any) -> Any:
        return rotations.compose(angles, self.convention)

    def decompose(self, matrix: Any) -> Any:
        return rotations.decompose(matrix, self.convention)


ADAPTER = EulerlabAdapter()
