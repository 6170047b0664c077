"""eulerlab: property-based verification and fitting toolkit for Euler angles.

The core (this package's top level): :func:`compose` / :func:`decompose` for every Euler
convention (:mod:`eulerlab.conventions`), to a few ulps at any distance from gimbal lock;
quaternion conversions; :mod:`eulerlab.ambiguity` for the non-uniqueness classes and the lock
family; :mod:`eulerlab.so3` for exp/log/projection/Haar; :mod:`eulerlab.oracle` for an mpmath
reference.
"""

from importlib.metadata import PackageNotFoundError, version

from . import ambiguity, conventions, oracle, so3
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

try:
    __version__ = version("eulerlab")
except PackageNotFoundError:  # running from a source tree without installation
    __version__ = "0+unknown"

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
