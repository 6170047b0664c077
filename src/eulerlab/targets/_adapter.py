"""Base classes for adapters: a family of conventions, the library's own names for them, and a
clear message when the library is missing."""

from __future__ import annotations

import importlib
from dataclasses import dataclass, replace
from types import ModuleType
from typing import Self

from ..conventions import SEQUENCES
from ..errors import MissingLibrary

EXTRA_HINT = "pip install 'eulerlab[thirdparty]'"


def require(module: str, package: str) -> ModuleType:
    """Import ``module`` or raise :class:`MissingLibrary` naming the pip package and the extra."""
    try:
        return importlib.import_module(module)
    except ImportError:
        raise MissingLibrary(f"{package} is not installed: {EXTRA_HINT} (or pip install {package})") from None


@dataclass(frozen=True)
class BatchedAdapter:
    """An adapter over several conventions; subclasses implement ``compose``/``decompose`` for
    ``self.convention``. ``names`` maps eulerlab sequences to the library's own names."""

    convention: str = "ZYX"
    conventions: tuple[str, ...] = SEQUENCES
    batched: bool = True
    degrees: bool = False
    library: tuple[str, str] | None = None  # (module to import, pip package), checked on load

    def for_seq(self, seq: str) -> Self:
        """The same adapter for convention ``seq`` (raises ValueError when the library does not offer it)."""
        if seq not in self.conventions:
            raise ValueError(f"{type(self).__name__} does not offer {seq!r}; it offers {', '.join(self.conventions)}")
        return replace(self, convention=seq)


@dataclass(frozen=True)
class ScalarAdapter(BatchedAdapter):
    """An adapter whose library takes one matrix / one triple at a time."""

    batched: bool = False
