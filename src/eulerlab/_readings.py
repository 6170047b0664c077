"""Name the convention an implementation really implements, when it is not the declared one.

The search space: the 24 three-axis sequences (or all sequences with the same number of axes) x
the 6 orders of the arguments x the transpose (passive vs active rotation) x the angle unit
(radians, degrees read as radians, radians read as degrees). A candidate matches when it
reproduces the implementation on every probe input to 1e-6.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from . import _rotations
from .conventions import Convention, convention
from .targets._load import Target

__all__ = ["UNIT_SCALES", "Identified", "candidates", "compose_candidate", "describe_candidate", "identify_compose",
           "identify_decompose"]

_UNITS = {"radians": 1.0, "degrees": math.pi / 180, "radians read as degrees": 180 / math.pi}
#: The angle units searched: name -> the factor that turns the given numbers into radians.
UNIT_SCALES: dict[str, float] = dict(_UNITS)


@dataclass(frozen=True)
class Identified:
    """A candidate that reproduces the implementation."""

    seq: str
    order: tuple[int, ...]
    transposed: bool
    unit: str

    def describe(self, declared: Convention) -> str:
        """A sentence naming what the implementation really does, against what it ``declared``."""
        dk = "intrinsic" if declared.intrinsic else "extrinsic"
        return f"implements {describe_candidate(self)}, not {dk} {declared.seq}"


def describe_candidate(c: Identified) -> str:
    """The convention ``c`` stands for, as a phrase: e.g. ``intrinsic ZYX with the angles in the order
    (a3, a2, a1) transposed (a passive rotation) (angles scaled pi/180)``."""
    kind = "intrinsic" if convention(c.seq).intrinsic else "extrinsic"
    parts = [f"{kind} {c.seq}"]
    if c.order != tuple(range(len(c.order))):
        parts.append(f"with the angles in the order ({', '.join(f'a{i + 1}' for i in c.order)})")
    if c.transposed:
        parts.append("transposed (a passive rotation)")
    if c.unit != "radians":
        parts.append(f"({'angles scaled pi/180' if c.unit == 'degrees' else 'angles scaled 180/pi'})")
    return " ".join(parts)


def _candidate_seqs(n_axes: int) -> list[str]:
    axes = "xyz"
    out = []
    for combo in itertools.product(range(3), repeat=n_axes):
        if any(a == b for a, b in zip(combo, combo[1:], strict=False)):
            continue
        s = "".join(axes[c] for c in combo)
        out += [s.upper(), s]
    return out


def _candidates(conv: Convention) -> list[Identified]:
    orders = list(itertools.permutations(range(conv.n_axes)))
    return [
        Identified(seq, order, transposed, unit)
        for seq in _candidate_seqs(conv.n_axes)
        for order in orders
        for transposed in (False, True)
        for unit in _UNITS
    ]


def candidates(n_axes: int) -> list[Identified]:
    """Every candidate with ``n_axes`` (1 to 3) angles: each sequence of that many axes (both kinds)
    x the orders of the angles x transposed or not x each unit of :data:`UNIT_SCALES`."""
    if n_axes not in (1, 2, 3):
        raise ValueError(f"n_axes must be 1, 2 or 3, got {n_axes!r}")
    return _candidates(convention("XYZ"[:n_axes]))


def compose_candidate(c: Identified, angles: np.ndarray) -> np.ndarray:
    """(n, 3, 3): the rotation matrices candidate ``c`` makes of ``angles`` (n, number of axes):
    columns reordered by ``c.order``, scaled to radians by ``c.unit``, composed in ``c.seq``,
    transposed if ``c.transposed``."""
    return _compose_candidate(c, np.asarray(angles, dtype=np.float64))


def _compose_candidate(c: Identified, angles: np.ndarray) -> np.ndarray:
    a = angles[:, list(c.order)] * _UNITS[c.unit]
    m = _rotations.compose(a, c.seq)
    return np.swapaxes(m, -1, -2) if c.transposed else m


def _simplest_first(found: list[Identified]) -> list[Identified]:
    return sorted(found, key=lambda c: (c.order != tuple(range(len(c.order))), c.transposed, c.unit != "radians"))


def identify_compose(target: Target, rng: np.random.Generator) -> list[Identified]:
    """Candidates whose compose equals the target's compose on random angles, simplest first."""
    angles = rng.uniform(-1.4, 1.4, (8, target.conv.n_axes))
    got = target.compose(angles).values
    if not np.isfinite(got).all():
        return []
    return _simplest_first(
        [c for c in _candidates(target.conv) if np.max(np.abs(_compose_candidate(c, angles) - got)) < 1e-6])


def identify_decompose(target: Target, rng: np.random.Generator) -> list[Identified]:
    """Candidates whose compose maps the target's decompose outputs back to random _rotations."""
    conv = target.conv
    if conv.n_axes == 3:
        from . import so3

        matrices = so3.random_rotations(8, rng)
        out = target.decompose(matrices).values
        if not np.isfinite(out).all():
            return []
        return _simplest_first(
            [c for c in _candidates(conv) if np.max(np.abs(_compose_candidate(c, out) - matrices)) < 1e-6])
    # fewer axes express only their own family: probe each candidate with members of its family
    angles = rng.uniform(-1.2, 1.2, (8, conv.n_axes))
    found = []
    for c in _candidates(conv):
        m = _compose_candidate(c, angles)
        out = target.decompose(m).values
        if np.isfinite(out).all() and np.max(np.abs(_compose_candidate(c, out) - m)) < 1e-6:
            found.append(c)
    return _simplest_first(found)
