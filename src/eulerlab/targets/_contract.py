"""The contract an implementation under test satisfies, stated once.

An implementation is any object (a module, a class instance, an adapter) with ``convention`` and
at least one of ``compose`` / ``decompose`` (the matrix functions) or ``from_quaternion`` /
``to_quaternion`` (the quaternion functions, with ``quaternion_layout``); optional attributes refine
how it is called. The adapters in :mod:`eulerlab.adapters` and every member of the test corpus
satisfy it.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["DIRECTIONS", "QUATERNION_LAYOUTS", "Adapter", "Composer", "Decomposer", "Implementation",
           "QuaternionComposer", "QuaternionDecomposer", "satisfies"]

#: the functions a target may offer: the matrix pair, then the quaternion pair
DIRECTIONS = ("compose", "decompose", "from_quaternion", "to_quaternion")
#: how a target orders a quaternion's components (scalar first, or last as scipy and Eigen's storage)
QUATERNION_LAYOUTS = ("wxyz", "xyzw")


@runtime_checkable
class Composer(Protocol):
    """``compose(angles)``: (k,) angles (or (n, k) when ``batched``) in the convention's order,
    radians unless ``degrees`` -> (3, 3) (or (n, 3, 3)) rotation matrices."""

    convention: str

    def compose(self, angles: NDArray[np.float64]) -> ArrayLike:
        """Angles -> rotation matrix (shapes and units as the class says)."""
        ...


@runtime_checkable
class Decomposer(Protocol):
    """``decompose(matrix)``: a (3, 3) rotation matrix (or (n, 3, 3) when ``batched``) -> (k,)
    angles (or (n, k)) in the convention's order, radians unless ``degrees``. It may raise
    ValueError for input it refuses (reflections, NaN); a batched one may raise
    :class:`~eulerlab.errors.RowErrors` to refuse some rows only."""

    convention: str

    def decompose(self, matrix: NDArray[np.float64]) -> ArrayLike:
        """Rotation matrix -> angles (shapes and units as the class says)."""
        ...


@runtime_checkable
class QuaternionDecomposer(Protocol):
    """``from_quaternion(q)``: a (4,) quaternion (or (n, 4) when ``batched``) in the components'
    order ``quaternion_layout`` says (``"wxyz"`` or ``"xyzw"``), Hamilton's convention (the rotation
    of a unit q is the matrix of q v q*) -> (k,) angles (or (n, k)) in the convention's order,
    radians unless ``degrees``. Real quaternions are not quite unit (float32 storage, integration
    drift): it should normalise them or refuse them with a ValueError; it may refuse a zero or
    non-finite one the same way."""

    convention: str
    quaternion_layout: str

    def from_quaternion(self, quaternion: NDArray[np.float64]) -> ArrayLike:
        """Quaternion -> angles (shapes, layout and units as the class says)."""
        ...


@runtime_checkable
class QuaternionComposer(Protocol):
    """``to_quaternion(angles)``: (k,) angles (or (n, k) when ``batched``) -> a (4,) unit quaternion
    (or (n, 4)) in the order ``quaternion_layout`` says, of either sign."""

    convention: str
    quaternion_layout: str

    def to_quaternion(self, angles: NDArray[np.float64]) -> ArrayLike:
        """Angles -> unit quaternion (shapes, layout and units as the class says)."""
        ...


@runtime_checkable
class Implementation(Composer, Decomposer, Protocol):
    """Both directions. Optional attributes (read with defaults, so not part of the Protocol's
    required members): ``degrees: bool = False``, ``batched: bool = False``, ``ranges`` (per-angle
    ``(lo, hi)`` in radians, default the canonical box), ``compose_only: bool = False``, and for
    multi-convention adapters ``conventions: tuple[str, ...]`` with ``for_seq(seq)`` returning the
    implementation for one of them."""


@runtime_checkable
class Adapter(Protocol):
    """A library's implementation over the conventions it offers (what ``eulerlab.adapters.load``
    gives): ``conventions`` lists them, ``for_seq(seq)`` is the implementation for one of them."""

    @property
    def conventions(self) -> tuple[str, ...]:
        """The sequences the library offers, in eulerlab's spelling."""
        ...

    def for_seq(self, seq: str) -> object:
        """The implementation for ``seq`` (one of :attr:`conventions`)."""
        ...


def satisfies(obj: object) -> bool:
    """True when ``obj`` offers at least one of the four functions (``convention`` is a string)."""
    return isinstance(getattr(obj, "convention", None), str) and isinstance(
        obj, Composer | Decomposer | QuaternionDecomposer | QuaternionComposer)
