"""Built-in adapters: names usable as ``eulerlab check NAME``.

An adapter is an implementation object (see :mod:`eulerlab.properties.target`) that also lists the
``conventions`` its library offers and builds a per-convention object with ``for_seq(seq)``.
Adapters map a library's conventions honestly: they never fix the library's output.
"""

from __future__ import annotations

import importlib
from typing import Any

__all__ = ["REGISTRY", "load"]

#: adapter name -> module defining ``ADAPTER``
REGISTRY: dict[str, str] = {
    "eulerlab": "eulerlab.adapters.reference",
    "scipy": "eulerlab.adapters.scipy_rotation",
}


def load(name: str) -> Any:
    """The adapter object registered as ``name``."""
    if name not in REGISTRY:
        raise ValueError(f"unknown adapter {name!r}; expected one of {', '.join(REGISTRY)}")
    return importlib.import_module(REGISTRY[name]).ADAPTER
