"""eulerlab: property-based verification and fitting toolkit for Euler angles.

The core (this package's top level): :func:`compose` / :func:`decompose` for every Euler
convention (:mod:`eulerlab.conventions`), to a few ulps at any distance from gimbal lock;
quaternion conversions; :mod:`eulerlab.ambiguity` for the non-uniqueness classes and the lock
family; :mod:`eulerlab.so3` for exp/log/projection/Haar; :mod:`eulerlab.oracle` for an mpmath
reference.
"""

from __future__ import annotations

import importlib
from types import ModuleType

from . import ambiguity, conventions, so3
from ._identification import identify
from ._rotations import (
    LOCK_POLICIES,
    ORTHOGONALITY_TOL,
    compose,
    compose_quaternion,
    decompose,
    decompose_quaternion,
    matrix_to_quaternion,
    quaternion_to_matrix,
)
from .conventions import PRESETS, SEQUENCES, Convention, convention

__all__ = [
    "LOCK_POLICIES",
    "ORTHOGONALITY_TOL",
    "PRESETS",
    "SEQUENCES",
    "Convention",
    "__version__",
    "ambiguity",
    "compose",
    "compose_quaternion",
    "convention",
    "conventions",
    "decompose",
    "decompose_quaternion",
    "identify",
    "matrix_to_quaternion",
    "oracle",
    "quaternion_to_matrix",
    "so3",
]


def __getattr__(name: str) -> str | ModuleType:
    """``__version__`` and :mod:`eulerlab.oracle` on first use (PEP 562): every worker process and
    command imports this package, and ``importlib.metadata`` and mpmath are 60 ms of a 210 ms
    start that most of them never use (measured 2026-12-25)."""
    if name == "oracle":
        return importlib.import_module(".oracle", __name__)
    if name == "__version__":
        from importlib.metadata import PackageNotFoundError, version

        try:
            return version("eulerlab")
        except PackageNotFoundError:  # running from a source tree without installation
            return "0+unknown"
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
