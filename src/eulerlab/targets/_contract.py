"""The contract an implementation under test satisfies, stated once.

An implementation is any object (a module, a class instance, an adapter) with ``convention`` and
at least one of ``compose`` / ``decompose``; optional attributes refine how it is called. The
adapters in :mod:`eulerlab.adapters` and every member of the test corpus satisfy it.
"""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

__all__ = ["Composer", "Decomposer", "Implementation", "satisfies"]


@runtime_checkable
class Composer(Protocol):
    """``compose(angles)``: (k,) angles (or (n, k) when ``batched``) in the convention's order,
    radians unless ``degrees`` -> (3, 3) (or (n, 3, 3)) rotation matrices."""

    convention: str

    def compose(self, angles: Any) -> Any:
        """Angles -> rotation matrix (shapes and units as the class says)."""
        ...


@runtime_checkable
class Decomposer(Protocol):
    """``decompose(matrix)``: a (3, 3) rotation matrix (or (n, 3, 3) when ``batched``) -> (k,)
    angles (or (n, k)) in the convention's order, radians unless ``degrees``. It may raise
    ValueError for input it refuses (reflections, NaN); a batched one may raise
    :class:`~eulerlab.errors.RowErrors` to refuse some rows only."""

    convention: str

    def decompose(self, matrix: Any) -> Any:
        """Rotation matrix -> angles (shapes and units as the class says)."""
        ...


@runtime_checkable
class Implementation(Composer, Decomposer, Protocol):
    """Both directions. Optional attributes (read with defaults, so not part of the Protocol's
    required members): ``degrees: bool = False``, ``batched: bool = False``, ``ranges`` (per-angle
    ``(lo, hi)`` in radians, default the canonical box), ``compose_only: bool = False``, and for
    multi-convention adapters ``conventions: tuple[str, ...]`` with ``for_seq(seq)`` returning the
    implementation for one of them."""


def satisfies(obj: Any) -> bool:
    """True when ``obj`` is a composer, a decomposer or both (``convention`` is a string)."""
    return isinstance(getattr(obj, "convention", None), str) and isinstance(obj, Composer | Decomposer)
