"""Built-in adapters: names usable as ``eulerlab check NAME``.

An adapter is an implementation object (see :mod:`eulerlab.targets._load`) that also lists the
``conventions`` its library offers and builds a per-convention object with ``for_seq(seq)``.
Adapters map a library's conventions honestly: they never fix the library's output.
"""

from __future__ import annotations

import importlib

from ..errors import MissingLibrary
from ..targets import Adapter, require
from ._native import NATIVE, build, status

__all__ = ["NATIVE", "REGISTRY", "MissingLibrary", "build", "load", "names", "out_of_process", "status"]

#: adapter name -> module defining ``ADAPTER``
REGISTRY: dict[str, str] = {
    "eulerlab": "eulerlab.adapters._reference",
    "scipy": "eulerlab.adapters._scipy_rotation",
    "transforms3d": "eulerlab.adapters._transforms3d_euler",
    "pytransform3d": "eulerlab.adapters._pytransform3d_rotations",
    "spatialmath": "eulerlab.adapters._spatialmath_base",
    "pyglm": "eulerlab.adapters._pyglm_quat",
    "jaxlie": "eulerlab.adapters._jaxlie_so3",
    "numpy-quaternion": "eulerlab.adapters._numpy_quaternion",
}


def names() -> list[str]:
    """Every adapter name: Python libraries, then the other languages'."""
    return [*REGISTRY, *NATIVE]


def load(name: str) -> Adapter:
    """The adapter object registered as ``name`` (raises MissingLibrary when it cannot run here)."""
    if name in NATIVE:
        state = status(name)
        if state != "available":
            raise MissingLibrary(f"{name} is {state}")
        return NATIVE[name]
    if name not in REGISTRY:
        raise ValueError(f"unknown adapter {name!r}; expected one of {', '.join(names())}")
    adapter: Adapter = importlib.import_module(REGISTRY[name]).ADAPTER
    library: tuple[str, str] | None = getattr(adapter, "library", None)  # (module, pip package)
    if library:
        require(*library)  # a clear MissingLibrary naming the pip extra, before any call
    return adapter


def out_of_process(name: str) -> bool:
    """True for the adapters of other languages: each runs as a program of its own, needing no worker."""
    return name in NATIVE
