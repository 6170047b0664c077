"""A small base class for batched adapters over a family of conventions."""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ..conventions import SEQUENCES


@dataclass(frozen=True)
class BatchedAdapter:
    """Subclasses implement ``compose`` / ``decompose`` for ``self.convention``."""

    convention: str = "ZYX"
    conventions: tuple[str, ...] = SEQUENCES
    batched: bool = True
    degrees: bool = False

    def for_seq(self, seq: str) -> Any:
        if seq not in self.conventions:
            raise ValueError(f"{type(self).__name__} does not offer {seq!r}; it offers {', '.join(self.conventions)}")
        return replace(self, convention=seq)

    @staticmethod
    def as_array(x: Any) -> np.ndarray:
        return np.asarray(x, dtype=float)
