"""Readings of Euler angles: the one model of "which convention, spelled how".

A :class:`Reading` says how numbers that claim to be Euler angles turn into rotations: the
sequence (``"ZYX"`` intrinsic, ``"xyz"`` extrinsic, 1 to 3 axes), the order of the angles (which
given angle feeds which rotation of the sequence), the unit (radians, degrees, or radians scaled
by pi/180 once too often), transposed or not (a passive rotation, a column-major matrix, a
conjugated quaternion) and, for quaternion data, the layout (``"wxyz"`` or ``"xyzw"``).

The same model serves two searches: :func:`eulerlab.identify` names the readings that link logged
angles to logged rotations (data), and the property engine's root causes name the reading an
*implementation* really follows when it is not the declared one. :func:`readings` lists the
search space: every sequence with the same number of axes x the orders x the units x transposed
or not.

This module is core: it imports only the rotations and the floor (no engine, no targets).
"""

from __future__ import annotations

import functools
import itertools
import math
import operator
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _rotations
from .conventions import Convention, convention

__all__ = ["LAYOUTS", "UNIT_SCALES", "UNITS", "Reading", "readings"]

#: The angle units searched: name -> the factor that turns the given numbers into radians.
UNIT_SCALES: dict[str, float] = {"radians": 1.0, "degrees": math.pi / 180, "radians read as degrees": 180 / math.pi}
#: The unit names, simplest first.
UNITS: tuple[str, ...] = tuple(UNIT_SCALES)
#: Quaternion layouts: the scalar first or last.
LAYOUTS: tuple[str, ...] = ("wxyz", "xyzw")


@dataclass(frozen=True, kw_only=True)
class Reading:
    """How angles turn into rotations: ``compose(angles[:, order] * scale, seq)``, transposed if
    ``transposed``.

    Attributes:
        seq: the sequence (``"ZYX"`` intrinsic, ``"xyz"`` extrinsic, 1 to 3 axes).
        order: 0-based angle positions feeding the sequence's first, second, third angle
            (default: in order, ``(0, 1, 2)`` for three axes).
        unit: a key of :data:`UNIT_SCALES`: ``"radians"``, ``"degrees"`` or
            ``"radians read as degrees"`` (numbers that are radians times pi/180).
        transposed: the rotations are the transpose of the composed matrices (a passive
            rotation, a column-major matrix or a conjugated quaternion).
        layout: ``"wxyz"`` or ``"xyzw"`` for quaternion data; None for matrices and for
            implementations.

    Raises:
        ValueError: an unknown sequence, unit or layout, or an order that is not a permutation
            of the sequence's angles (naming the bad value).
    """

    seq: str
    order: tuple[int, ...] = ()
    unit: str = "radians"
    transposed: bool = False
    layout: str | None = None

    def __post_init__(self) -> None:
        conv = convention(self.seq)  # raises ValueError naming a bad sequence
        n = conv.n_axes
        try:
            order = tuple(operator.index(i) for i in self.order) or tuple(range(n))
        except (TypeError, ValueError):
            raise ValueError(f"order must be a permutation of {tuple(range(n))}, got {self.order!r}") from None
        if sorted(order) != list(range(n)):
            raise ValueError(f"order must be a permutation of {tuple(range(n))} for {self.seq!r}, got {self.order!r}")
        if self.unit not in UNIT_SCALES:
            raise ValueError(f"unknown angle unit {self.unit!r}; expected one of {', '.join(map(repr, UNITS))}")
        if self.layout is not None and self.layout not in LAYOUTS:
            raise ValueError(f"unknown quaternion layout {self.layout!r}; expected one of {LAYOUTS} or None")
        object.__setattr__(self, "seq", conv.seq)  # a preset's name becomes its sequence
        object.__setattr__(self, "order", order)
        object.__setattr__(self, "transposed", bool(self.transposed))

    @property
    def scale(self) -> float:
        """The factor that turns the given angles into radians."""
        return UNIT_SCALES[self.unit]

    @property
    def in_order(self) -> bool:
        """True when the angles feed the sequence in the order given."""
        return self.order == tuple(range(len(self.order)))

    @property
    def plain(self) -> bool:
        """True when the reading corrects nothing but (perhaps) the sequence's name: the angles
        in order, in radians, not transposed."""
        return self.in_order and not self.transposed and self.unit == "radians"

    @property
    def corrections(self) -> int:
        """How many corrections the reading makes: angles reordered, transposed, another unit."""
        return (not self.in_order) + self.transposed + (self.unit != "radians")

    def _changes(self) -> list[tuple[str, str]]:
        """What the reading changes (the order, the transpose, the unit), each in words and in short."""
        order = ", ".join(f"a{i + 1}" for i in self.order)
        out = []
        if not self.in_order:
            out.append((f"the angles in the order ({order})", f"angles ({order})"))
        if self.transposed:
            out.append(("the matrix transposed (a passive rotation)", "transposed"))
        if self.unit == "degrees":
            out.append(("the angles in degrees", "in degrees"))
        elif self.unit != "radians":
            out.append(("the angles in radians where degrees are declared", "radians where degrees are declared"))
        return out

    @property
    def label(self) -> str:
        """The reading in a few words, for tables and verdicts: ``"xyz"``, ``"ZYX, transposed"``,
        ``"ZYX, in degrees"``, ``"ZYX, angles (a3, a2, a1)"``."""
        return ", ".join([self.seq, *(short for _, short in self._changes())])

    @property
    def phrase(self) -> str:
        """The convention this reading stands for, in plain words: e.g. ``intrinsic ZYX with the
        angles in the order (a3, a2, a1), the matrix transposed (a passive rotation) and the angles in
        degrees``."""
        kind = "intrinsic" if convention(self.seq).intrinsic else "extrinsic"
        changes = [words for words, _ in self._changes()]
        if not changes:
            return f"{kind} {self.seq}"
        return f"{kind} {self.seq} with " + (changes[0] if len(changes) == 1 else
                                             ", ".join(changes[:-1]) + " and " + changes[-1])

    def describe(self, declared: Convention) -> str:
        """A sentence naming what an implementation read this way really does, against the
        convention it ``declared``: ``implements extrinsic zyx, not intrinsic ZYX``; for the
        declared sequence itself, ``follows the declared intrinsic ZYX, but with the angles in
        degrees``."""
        kind = "intrinsic" if declared.intrinsic else "extrinsic"
        if self.seq == declared.seq:
            return f"follows the declared {self.phrase.replace(' with ', ', but with ', 1)}"
        return f"implements {self.phrase}, not {kind} {declared.seq}"

    def counterpart(self) -> Reading:
        """The same rotations spelled in the other kind: intrinsic ``"ABC"`` on angles (p0, p1,
        p2) is extrinsic ``"cba"`` on (p2, p1, p0)."""
        return Reading(seq=convention(self.seq).counterpart.seq, order=tuple(reversed(self.order)), unit=self.unit,
                       transposed=self.transposed, layout=self.layout)

    def compose(self, angles: ArrayLike) -> NDArray[np.float64]:
        """(n, 3, 3): the rotation matrices this reading makes of ``angles`` (n, number of axes):
        columns taken in ``order``, scaled to radians, composed in ``seq``, transposed if
        ``transposed``.

        Raises:
            ValueError: ``angles`` is not 2-d with one column per axis of ``seq``.
        """
        a = np.asarray(angles, dtype=np.float64)
        if a.ndim != 2 or a.shape[1] != len(self.order):
            raise ValueError(f"angles must have shape (n, {len(self.order)}) for {self.seq!r}, got {a.shape}")
        m = np.asarray(_rotations.compose(a[:, list(self.order)] * self.scale, self.seq), dtype=np.float64)
        return np.swapaxes(m, -1, -2) if self.transposed else m


def _sequences(n_axes: int) -> list[str]:
    """Every sequence of ``n_axes`` axes, intrinsic then extrinsic spelling of each."""
    out = []
    for combo in itertools.product(range(3), repeat=n_axes):
        if any(a == b for a, b in zip(combo, combo[1:], strict=False)):
            continue
        s = "".join("xyz"[c] for c in combo)
        out += [s.upper(), s]
    return out


def readings(n_axes: int) -> list[Reading]:
    """Every reading with ``n_axes`` (1 to 3) angles and no layout: each sequence of that many axes
    (both kinds) x the orders of the angles x transposed or not x each unit of :data:`UNIT_SCALES`.

    Raises:
        ValueError: ``n_axes`` is not 1, 2 or 3.
    """
    if n_axes not in (1, 2, 3):
        raise ValueError(f"n_axes must be 1, 2 or 3, got {n_axes!r}")
    return list(_all_readings(n_axes))


@functools.cache
def _all_readings(n_axes: int) -> tuple[Reading, ...]:
    return tuple(Reading(seq=seq, order=order, unit=unit, transposed=transposed)
                 for seq in _sequences(n_axes)
                 for order in itertools.permutations(range(n_axes))
                 for transposed in (False, True)
                 for unit in UNITS)
