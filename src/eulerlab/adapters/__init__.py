"""Built-in adapters: names usable as ``eulerlab check NAME``.

An adapter is an implementation object (see :mod:`eulerlab.properties.target`) that also lists the
``conventions`` its library offers and builds a per-convention object with ``for_seq(seq)``.
Adapters map a library's conventions honestly: they never fix the library's output.
"""

from __future__ import annotations

import importlib
from typing import Any

from ._base import MissingLibrary, require

__all__ = ["REGISTRY", "MissingLibrary", "load", "names"]

#: adapter name -> module defining ``ADAPTER``
REGISTRY: dict[str, str] = {
    "eulerlab": "eulerlab.adapters.reference",
    "scipy": "eulerlab.adapters.scipy_rotation",
    "transforms3d": "eulerlab.adapters.transforms3d_euler",
    "pytransform3d": "eulerlab.adapters.pytransform3d_rotations",
    "spatialmath": "eulerlab.adapters.spatialmath_base",
    "pyglm": "eulerlab.adapters.pyglm_quat",
    "jaxlie": "eulerlab.adapters.jaxlie_so3",
    "numpy-quaternion": "eulerlab.adapters.numpy_quaternion",
}


def names() -> list[str]:
    """Every adapter name: Python libraries, then the other languages'."""
    from .native import NATIVE

    return [*REGISTRY, *NATIVE]


def load(name: str) -> Any:
    """The adapter object registered as ``name`` (raises MissingLibrary when it cannot run here)."""
    from .native import NATIVE, status

    if name in NATIVE:
        state = status(name)
        if state != "available":
            raise MissingLibrary(f"{name} is {state}")
        return NATIVE[name]
    if name not in REGISTRY:
        raise ValueError(f"unknown adapter {name!r}; expected one of {', '.join(names())}")
    adapter = importlib.import_module(REGISTRY[name]).ADAPTER
    if getattr(adapter, "library", None):
        require(*adapter.library)  # a clear MissingLibrary naming the pip extra, before any call
    return adapter
