"""Euler-angle conventions: parsing sequence strings, their kinds, locks, ranges and presets.

A sequence string follows scipy: one to three of ``x``, ``y``, ``z``, all upper case for an
*intrinsic* sequence (rotations about the moving body axes) or all lower case for an *extrinsic*
sequence (rotations about the fixed axes); consecutive axes must differ.

* intrinsic ``"ABC"`` with angles ``(a1, a2, a3)``: ``R = R_A(a1) @ R_B(a2) @ R_C(a3)``
* extrinsic ``"abc"`` with angles ``(a1, a2, a3)``: ``R = R_c(a3) @ R_b(a2) @ R_a(a1)``

so intrinsic ``"ABC"(a1, a2, a3)`` is extrinsic ``"cba"(a3, a2, a1)``. Three-axis sequences are
*Tait–Bryan* (all axes differ, middle angle in [-pi/2, pi/2], gimbal lock at ±pi/2) or *proper
Euler* (first axis == last, middle angle in [0, pi], lock at 0 and pi).
"""

from __future__ import annotations

import difflib
import math
from dataclasses import dataclass
from functools import cache
from typing import Literal

__all__ = [
    "Convention",
    "PRESETS",
    "SEQUENCES",
    "TAIT_BRYAN",
    "PROPER_EULER",
    "convention",
]

Kind = Literal["tait-bryan", "proper", "two-axis", "one-axis"]

_AXIS_INDEX = {"x": 0, "y": 1, "z": 2}
_ALLOWED = (
    "1 to 3 of the axes x, y, z, all upper case (intrinsic) or all lower case (extrinsic), "
    "no axis twice in a row, e.g. 'ZYX', 'xyz', 'ZXZ' or 'XZ'"
)


def _three_axis(proper: bool) -> tuple[str, ...]:
    seqs = []
    for a in "XYZ":
        for b in "XYZ":
            if b == a:
                continue
            if proper:
                seqs.append(a + b + a)
            else:
                seqs.append(a + b + next(c for c in "XYZ" if c not in (a, b)))
    return tuple(seqs)


#: The 6 intrinsic Tait–Bryan sequences (``"XYZ"``, ``"XZY"``, ...).
TAIT_BRYAN: tuple[str, ...] = _three_axis(proper=False)
#: The 6 intrinsic proper Euler sequences (``"XYX"``, ``"XZX"``, ...).
PROPER_EULER: tuple[str, ...] = _three_axis(proper=True)
#: All 24 three-axis sequences: 12 intrinsic (upper case) then 12 extrinsic (lower case).
SEQUENCES: tuple[str, ...] = (
    TAIT_BRYAN
    + PROPER_EULER
    + tuple(s.lower() for s in TAIT_BRYAN)
    + tuple(s.lower() for s in PROPER_EULER)
)


@dataclass(frozen=True)
class Convention:
    """A parsed Euler sequence.

    Build one with :func:`convention` (which also accepts preset names); the fields below are
    derived from ``seq`` and never need to be given by hand.

    Attributes:
        seq: the sequence string, e.g. ``"ZYX"`` (intrinsic) or ``"xyz"`` (extrinsic).
        axes: axis indices (0 = x, 1 = y, 2 = z) in argument order.
        intrinsic: True for upper-case (body-axis) sequences.
        name: a preset name if the convention came from one, else ``seq``.
    """

    seq: str
    axes: tuple[int, ...]
    intrinsic: bool
    name: str

    @property
    def n_axes(self) -> int:
        """Number of angles, 1 to 3."""
        return len(self.axes)

    @property
    def kind(self) -> Kind:
        """``"tait-bryan"``, ``"proper"``, ``"two-axis"`` or ``"one-axis"``."""
        if self.n_axes == 3:
            return "proper" if self.axes[0] == self.axes[2] else "tait-bryan"
        return "two-axis" if self.n_axes == 2 else "one-axis"

    @property
    def is_tait_bryan(self) -> bool:
        """True for three distinct axes (Cardan / nautical angles)."""
        return self.kind == "tait-bryan"

    @property
    def is_proper(self) -> bool:
        """True for first axis == last axis (classic Euler angles)."""
        return self.kind == "proper"

    @property
    def has_lock(self) -> bool:
        """True for three-axis sequences, which have a gimbal lock."""
        return self.n_axes == 3

    @property
    def lock_values(self) -> tuple[float, ...]:
        """Middle-angle values (radians) at which the sequence is locked; empty below 3 axes."""
        if self.is_tait_bryan:
            return (-math.pi / 2, math.pi / 2)
        if self.is_proper:
            return (0.0, math.pi)
        return ()

    @property
    def ranges(self) -> tuple[tuple[float, float], ...]:
        """Canonical closed range (radians) of each angle, in argument order.

        Outer angles lie in [-pi, pi] (the decomposition returns (-pi, pi]); the middle angle of a
        Tait–Bryan sequence in [-pi/2, pi/2], of a proper Euler sequence in [0, pi]. Sequences with
        fewer than three axes have no middle angle: every angle lies in [-pi, pi].
        """
        full = (-math.pi, math.pi)
        if self.is_tait_bryan:
            return (full, (-math.pi / 2, math.pi / 2), full)
        if self.is_proper:
            return (full, (0.0, math.pi), full)
        return (full,) * self.n_axes

    @property
    def counterpart(self) -> Convention:
        """The same rotations in the other kind: intrinsic ``"ABC"`` <-> extrinsic ``"cba"``.

        The angles must be given in reversed order: ``compose(a, c.seq) ==
        compose(a[..., ::-1], c.counterpart.seq)``.
        """
        flipped = self.seq[::-1]
        return convention(flipped.lower() if self.intrinsic else flipped.upper())

    @property
    def intrinsic_axes(self) -> tuple[int, ...]:
        """Axes in the order of the matrix product R = R_{axes[0]} @ R_{axes[1]} @ ..."""
        return self.axes if self.intrinsic else self.axes[::-1]

    @property
    def parity(self) -> int:
        """+1 when the (completed) intrinsic axis triple is a cyclic permutation of xyz, else -1."""
        i, j = self.intrinsic_axes[0], self.intrinsic_axes[1 % self.n_axes]
        if i == j:  # one-axis sequence: complete it cyclically
            return 1
        return 1 if (j - i) % 3 == 1 else -1

    def __str__(self) -> str:
        kind = "intrinsic" if self.intrinsic else "extrinsic"
        label = f"{self.name} = " if self.name != self.seq else ""
        return f"{label}{kind} {self.seq!r} ({self.kind})"


#: Named presets. ``"notes"`` is the seed notes' ``euler(alpha, theta, beta) = Rz(beta) Ry(theta)
#: Rx(alpha)``: extrinsic ``"xyz"`` with the angles in argument order.
PRESETS: dict[str, str] = {
    "notes": "xyz",
    "roll-pitch-yaw": "xyz",
    "aerospace": "ZYX",
    "yaw-pitch-roll": "ZYX",
    "goldstein": "ZXZ",
    "notes-xz": "XZ",
}


def _parse(seq: str, name: str) -> Convention:
    if not isinstance(seq, str):
        raise ValueError(f"Euler sequence must be a string, got {seq!r}; expected {_ALLOWED}")
    if not 1 <= len(seq) <= 3:
        raise ValueError(f"invalid Euler sequence {seq!r}: it has {len(seq)} axes; expected {_ALLOWED}")
    if any(c not in "xyzXYZ" for c in seq):
        bad = sorted({c for c in seq if c not in "xyzXYZ"})
        raise ValueError(f"invalid Euler sequence {seq!r}: unknown axis {bad}; expected {_ALLOWED}")
    if not (seq.isupper() or seq.islower()):
        raise ValueError(
            f"invalid Euler sequence {seq!r}: mixes upper case (intrinsic) and lower case "
            f"(extrinsic); expected {_ALLOWED}"
        )
    if any(a == b for a, b in zip(seq, seq[1:])):
        raise ValueError(f"invalid Euler sequence {seq!r}: an axis repeats consecutively; expected {_ALLOWED}")
    axes = tuple(_AXIS_INDEX[c.lower()] for c in seq)
    return Convention(seq=seq, axes=axes, intrinsic=seq.isupper(), name=name)


@cache
def _cached(seq: str) -> Convention:
    if seq in PRESETS:
        return _parse(PRESETS[seq], seq)
    try:
        return _parse(seq, seq)
    except ValueError as exc:
        close = _close_names(seq)
        if not close:
            raise
        raise ValueError(f"{exc}; did you mean {' or '.join(map(repr, close))}?") from None


def _close_names(seq: str) -> list[str]:
    """Sequences and preset names a mistyped ``seq`` may have meant: its all-upper and all-lower
    case forms where those are sequences (``'ZYx'``), then the closest spellings (``'ZYQ'``,
    ``'aerospce'``)."""
    same_letters = [s for s in (seq.upper(), seq.lower()) if s in SEQUENCES]
    spelled = difflib.get_close_matches(seq, [*SEQUENCES, *PRESETS], n=2, cutoff=0.6)
    return list(dict.fromkeys(same_letters + spelled))[:3]


def convention(seq: str | Convention) -> Convention:
    """Parse a sequence string or preset name into a :class:`Convention`.

    Args:
        seq: a scipy-style sequence (``"ZYX"``, ``"xyz"``, ``"ZXZ"``, ``"XZ"``), a preset name from
            :data:`PRESETS`, or a Convention (returned unchanged).

    Returns:
        A :class:`Convention` (axes, intrinsic or extrinsic, lock values, ranges, counterpart).

    Raises:
        ValueError: naming the string and what is allowed, for e.g. ``"XXY"``, ``"xYz"``,
            ``"abc"``, ``""`` or four axes.

    Examples:
        >>> from eulerlab import convention
        >>> c = convention("ZYX")
        >>> c.seq, c.intrinsic, c.n_axes
        ('ZYX', True, 3)
        >>> convention("aerospace").seq          # a preset
        'ZYX'
        >>> convention("ZYx")
        Traceback (most recent call last):
        ...
        ValueError: ...
    """
    if isinstance(seq, Convention):
        return seq
    if not isinstance(seq, str):
        raise ValueError(f"Euler sequence must be a string, got {seq!r}; expected {_ALLOWED}")
    return _cached(seq)
