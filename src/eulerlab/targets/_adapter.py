"""Base classes for adapters: a family of conventions, the library's own names for them, and a
clear message when the library is missing."""

from __future__ import annotations

import importlib
from dataclasses import dataclass, replace
from types import ModuleType
from typing import Self

from ..conventions import SEQUENCES, convention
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

    @property
    def label(self) -> str:
        """The library's name in messages: its pip package, else the class name without "Adapter"."""
        return self.library[1] if self.library else type(self).__name__.removesuffix("Adapter").lower()

    def for_seq(self, seq: str) -> Self:
        """The same adapter for convention ``seq``.

        Raises:
            ValueError: ``seq`` is not an Euler sequence (the message says why), or the library does
                not offer it (the message lists what it offers).
        """
        if seq not in self.conventions:
            convention(seq)  # a malformed sequence: say what is wrong with it
            raise ValueError(f"{self.label} does not offer {seq!r}; it offers {', '.join(self.conventions)}")
        return replace(self, convention=seq)


@dataclass(frozen=True)
class ScalarAdapter(BatchedAdapter):
    """An adapter whose library takes one matrix / one triple at a time."""

    batched: bool = False
