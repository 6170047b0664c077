"""Root causes: one misreading of the convention that explains many failures at once.

When a convention property fails, :mod:`._probe` names the readings (sequence x argument order x
transpose x unit; :class:`~eulerlab._readings.Reading`) that reproduce compose and decompose.
:func:`choose_reading` picks one :class:`TargetReading` (a reading per direction, on one
sequence); :func:`relabel` wraps the target so that it declares that sequence in radians (angles
permuted, unit scaled, matrix transposed, sequence relabelled) without changing the
implementation; the engine re-runs the catalogue on the wrapper, and :func:`root_causes` turns the
target reading into :class:`~.results.RootCause` objects, one per kind, with the families it
explains.

Choosing a target reading, in order of preference: it explains the directions whose convention
property failed; it covers both directions; it covers decompose (most of the catalogue runs on
it); it keeps the declared sequence (so an intrinsic ``"ZYX"`` that takes its angles reversed is
reported as ``"order"``, with a note that it equals extrinsic ``"xyz"``); compose and decompose
read alike; the fewest corrections; then the sequence's name (for a deterministic choice).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from .._readings import Reading
from ..conventions import Convention, convention
from ..errors import TargetError
from ..targets import CallResult, Target
from ._results import RootCause

__all__ = ["Relabelled", "TargetReading", "choose_reading", "declared_reading", "relabel", "root_causes"]

Direction = Literal["compose", "decompose"]


def _cost(r: Reading | None) -> int:
    return 0 if r is None else r.corrections


def _mapping(r: Reading) -> tuple[tuple[int, ...], bool, str]:
    return r.order, r.transposed, r.unit


def declared_reading(conv: Convention) -> Reading:
    """The reading that is the declared convention itself."""
    return Reading(seq=conv.seq)


@dataclass(frozen=True, kw_only=True)
class TargetReading:
    """How to read an implementation: the sequence it follows and, per direction, the reading
    that maps it onto that sequence (None: the direction is missing, or no reading of ``seq``
    reproduces it, and it is taken as it is).

    Attributes:
        seq: the sequence the implementation really follows.
        compose: the compose direction's reading (its ``seq`` is ``seq``), or None.
        decompose: the decompose direction's reading, or None.
        alone: per direction, its best reading of any sequence (what it follows on its own;
            for reports where the two directions disagree).
    """

    seq: str
    compose: Reading | None = None
    decompose: Reading | None = None
    alone: tuple[Reading | None, Reading | None] = field(default=(None, None), repr=False, compare=False)

    def of(self, direction: str) -> Reading | None:
        """The reading of ``direction`` (``"compose"`` or ``"decompose"``)."""
        if direction not in ("compose", "decompose"):
            raise ValueError(f"unknown direction {direction!r}; expected 'compose' or 'decompose'")
        return self.compose if direction == "compose" else self.decompose

    @property
    def label(self) -> str:
        """The whole reading in a few words (:attr:`Reading.label`): ``"xyz, transposed"``; each
        direction's where they differ (``"compose ZYX, in degrees; decompose ZYX"``)."""
        c, d = self.compose, self.decompose
        if c is not None and d is not None and c.label != d.label:
            return f"compose {c.label}; decompose {d.label}"
        mapped = c or d
        return mapped.label if mapped is not None else self.seq

    def corrects(self, declared: Convention) -> bool:
        """True when the target reading differs from the declared convention in a direction it maps."""
        mapped = [r for r in (self.compose, self.decompose) if r is not None]
        return bool(mapped) and (self.seq != declared.seq or not all(r.plain for r in mapped))


def choose_reading(declared: Convention, compose: list[Reading] | None, decompose: list[Reading] | None,
                   failing: tuple[str, ...] = ("compose", "decompose")) -> TargetReading | None:
    """The best target reading given the readings that reproduce each direction (None: the
    direction is missing; ``[]``: nothing reproduces it); ``failing`` names the directions whose
    convention property failed (a target reading must explain those first). None when nothing
    reproduces either direction. See the module docstring for the order of preference."""
    seqs = sorted({r.seq for r in (compose or []) + (decompose or [])})
    best: tuple[Any, ...] | None = None
    chosen = None
    alone = (min(compose or [], key=_cost, default=None), min(decompose or [], key=_cost, default=None))
    for seq in seqs:
        options_c: list[Reading | None] = [r for r in compose or [] if r.seq == seq] or [None]
        options_d: list[Reading | None] = [r for r in decompose or [] if r.seq == seq] or [None]
        for rc, rd in itertools.product(options_c, options_d):
            covered = {d for d, r in (("compose", rc), ("decompose", rd)) if r is not None}
            mismatch = rc is not None and rd is not None and _mapping(rc) != _mapping(rd)
            key = (-len(covered & set(failing)), -len(covered), rd is None, seq != declared.seq, mismatch,
                   _cost(rc) + _cost(rd), seq)
            if best is None or key < best:
                best, chosen = key, TargetReading(seq=seq, compose=rc, decompose=rd, alone=alone)
    return chosen


# --- the wrapper -----------------------------------------------------------------------------------

def _transposed(x: Any) -> Any:
    """A matrix argument (array or nested list) transposed; arrays as a view, in their dtype."""
    if isinstance(x, np.ndarray):
        return np.swapaxes(x, -1, -2)
    return np.swapaxes(np.asarray(x, dtype=float), -1, -2).tolist()


def _floats(x: Any) -> np.ndarray:
    arr = np.asarray(x)
    return arr if arr.dtype.kind == "f" else arr.astype(float)


class _RawFunction:
    """``compose`` / ``decompose`` of a relabelled target, callable on raw arguments."""

    def __init__(self, target: Relabelled, which: str):
        self.target, self.which = target, which

    def __call__(self, arg: Any) -> np.ndarray:
        return self.target.call_raw(self.which, arg)

    def __repr__(self) -> str:
        return f"<{self.which} of {self.target.name!r} read as {self.target.seq}>"


@dataclass(kw_only=True)
class Relabelled(Target):
    """An implementation read under another convention: it declares ``reading.seq`` in radians and
    maps each call onto the implementation (``inner``), which is not changed. Works for in-process
    and isolated targets (calls go through ``inner``), and for compose- or decompose-only ones.

    Attributes:
        inner: the target as loaded.
        reading: how to read it.
    """

    inner: Target
    reading: TargetReading

    def __post_init__(self) -> None:
        if self.compose_fn is not None:
            self.compose_fn = _RawFunction(self, "compose")
        if self.decompose_fn is not None:
            self.decompose_fn = _RawFunction(self, "decompose")

    def for_seq(self, seq: str) -> Target:
        """A relabelled target has one convention: its reading's."""
        raise TargetError(f"{self.name!r} read as {self.seq} has one convention; relabel the target for {seq!r}")

    def compose(self, angles: np.ndarray) -> CallResult:
        """(n, k) radians of ``reading.seq`` -> (n, 3, 3) via the implementation."""
        if self.compose_fn is None:
            raise TargetError(f"{self.name} has no compose")
        c = self.reading.compose
        if c is None:
            return self.inner.compose(angles)
        b = np.asarray(angles, dtype=float)
        a = np.empty_like(b)
        a[..., list(c.order)] = b / c.scale
        res = self.inner.compose(a)
        return CallResult(np.swapaxes(res.values, -1, -2) if c.transposed else res.values, res.errors, res.seconds)

    def decompose(self, matrices: np.ndarray) -> CallResult:
        """(n, 3, 3) -> (n, k) radians of ``reading.seq`` via the implementation."""
        if self.decompose_fn is None:
            raise TargetError(f"{self.name} has no decompose")
        c = self.reading.decompose
        if c is None:
            return self.inner.decompose(matrices)
        m = np.asarray(matrices, dtype=float)
        res = self.inner.decompose(np.swapaxes(m, -1, -2).copy() if c.transposed else m)
        return CallResult(res.values[..., list(c.order)] * c.scale, res.errors, res.seconds)

    def call_raw(self, which: str, arg: object) -> np.ndarray:
        """As :meth:`Target.call_raw`, through the reading: lists stay lists and float32 stays
        float32 where the reading allows; a mutation of a mapped copy is written back into ``arg``."""
        c = self.reading.of(which)
        if (self.compose_fn if which == "compose" else self.decompose_fn) is None:
            raise TargetError(f"{self.name} has no {which}")
        if c is None:
            return self.inner.call_raw(which, arg)
        if which == "decompose":
            out = _floats(self.inner.call_raw("decompose", _transposed(arg) if c.transposed else arg))
            out = np.radians(out) if self.inner.degrees else out
            if c.in_order and c.unit == "radians":
                return out
            scaled: np.ndarray = out[..., list(c.order)] * out.dtype.type(c.scale)
            return scaled
        if c.in_order and c.unit == "radians" and not self.inner.degrees:
            sent: Any = arg
        else:
            b = _floats(arg)
            x = np.empty_like(b)
            x[..., list(c.order)] = b / b.dtype.type(c.scale)
            x = np.degrees(x) if self.inner.degrees else x
            sent = x.tolist() if isinstance(arg, list | tuple) else x
        kept = np.array(sent, copy=True) if isinstance(sent, np.ndarray) else None
        out = self.inner.call_raw("compose", sent)
        if kept is not None and sent is not arg and not np.array_equal(sent, kept, equal_nan=True):
            _write_back(arg, sent, c, self.inner.degrees)
        return np.swapaxes(out, -1, -2) if c.transposed and np.ndim(out) >= 2 else out

    def loader(self) -> tuple[str, str]:
        """(imports, expression) that load this target again, for reproduction snippets."""
        imports = "from eulerlab.properties import Reading, TargetReading, load_target, relabel"
        return imports, f"relabel({self.inner.load_expression()}, {self.reading!r})"


def _write_back(arg: Any, sent: np.ndarray, c: Reading, degrees: bool) -> None:
    """The implementation changed the mapped copy of ``arg``: show that change in ``arg``."""
    if not isinstance(arg, np.ndarray) or not arg.flags.writeable:
        return
    x = np.radians(sent) if degrees else sent
    arg[...] = x[..., list(c.order)] * c.scale


def _ranges(target: Target, reading: TargetReading) -> tuple[tuple[float, float], ...] | None:
    """The declared output ranges, mapped as the decompose outputs are (None: the canonical box)."""
    c = reading.decompose
    if target.ranges is None or c is None:
        return None
    s = c.scale
    return tuple((target.ranges[i][0] * s, target.ranges[i][1] * s) for i in c.order)


def relabel(target: Target, reading: TargetReading) -> Relabelled:
    """``target`` read as ``reading`` (see :class:`Relabelled`).

    Args:
        target: a loaded target (in-process or isolated; compose- or decompose-only too).
        reading: the sequence and, per direction, the reading that maps the target onto it.

    Returns:
        A :class:`Relabelled` target that declares ``reading.seq`` in radians.

    Raises:
        ValueError: a direction's reading has another sequence than ``reading.seq``, or the
            sequence another number of angles than the target's.

    Examples:
        >>> import numpy as np, eulerlab
        >>> from eulerlab.properties import Reading, TargetReading, load_target, relabel
        >>> xyz = load_target("scipy", "xyz", isolate=False)          # extrinsic xyz is intrinsic ZYX, reversed
        >>> reading = Reading(seq="ZYX", order=(2, 1, 0))
        >>> zyx = relabel(xyz, TargetReading(seq="ZYX", compose=reading, decompose=reading))
        >>> a = np.array([[0.1, 0.2, 0.3]])
        >>> zyx.seq, bool(np.allclose(zyx.compose(a).values, eulerlab.compose(a, "ZYX")))
        ('ZYX', True)
    """
    conv = convention(reading.seq)
    for c in (reading.compose, reading.decompose):
        if c is not None and (c.seq != reading.seq or len(c.order) != conv.n_axes):
            raise ValueError(f"{c!r} does not belong to reading {reading.seq!r}; expected its sequence "
                             f"and {conv.n_axes} angles")
    if conv.n_axes != target.conv.n_axes:
        raise ValueError(f"reading {reading.seq!r} has {conv.n_axes} angles, the target {target.conv.n_axes}")
    return Relabelled(name=target.name, conv=conv, compose_fn=target.compose_fn, decompose_fn=target.decompose_fn,
                      degrees=False, batched=target.batched, ranges=_ranges(target, reading), seq_fixed=True,
                      worker=target.worker, inner=target, reading=reading)


# --- describing the causes -------------------------------------------------------------------------

def _kind_word(conv: Convention) -> str:
    return "intrinsic" if conv.intrinsic else "extrinsic"


def _angles(c: Reading) -> str:
    return ", ".join(f"a{i + 1}" for i in c.order)


def _order_detail(c: Reading, direction: str) -> str:
    s = c.seq
    text = {"compose": f"compose(a1, a2, a3) computes {s}({_angles(c)})",
            "decompose": f"decompose returns angles (a1, a2, a3) with R = {s}({_angles(c)})",
            "both": f"the angles are in another order: (a1, a2, a3) mean {s}({_angles(c)})"}[direction]
    if len(c.order) == 3 and c.order == (2, 1, 0):
        text += f" (the angles reversed: the same as {s[::-1].swapcase()} in argument order)"
    return text


def _unit_detail(c: Reading, direction: str, declared_degrees: bool) -> str:
    declared = "degrees" if declared_degrees else "radians"
    subject = {"compose": "compose reads its angles", "decompose": "decompose returns its angles",
               "both": "the angles are"}[direction]
    if c.unit == "degrees" and not declared_degrees:
        return f"{subject} in degrees, not radians as declared"
    if c.unit == "radians read as degrees" and declared_degrees:
        return f"{subject} in radians, not degrees as declared"
    factor = "pi/180" if c.unit == "degrees" else "180/pi"
    return f"{subject} scaled by {factor} against the declared {declared}"


def _transpose_detail(direction: str) -> str:
    return {"compose": "compose returns the transposed matrix (a passive rotation, a change of frame)",
            "decompose": "decompose reads its matrix transposed (as a passive rotation)",
            "both": "compose and decompose work with transposed matrices (passive rotations)"}[direction]


def _kinds(c: Reading, direction: str, declared: Convention, declared_degrees: bool) -> dict[str, tuple[Any, str]]:
    """kind -> (parameter, detail) for one direction's reading."""
    out: dict[str, tuple[Any, str]] = {}
    if c.seq != declared.seq:
        conv = convention(c.seq)
        out["convention"] = (c.seq, f"implements {_kind_word(conv)} {c.seq}, not {_kind_word(declared)} {declared.seq}")
    if not c.in_order:
        out["order"] = (c.order, _order_detail(c, direction))
    if c.transposed:
        out["transpose"] = (True, _transpose_detail(direction))
    if c.unit != "radians":
        out["degrees"] = (c.unit, _unit_detail(c, direction, declared_degrees))
    return out


def _what(c: Reading | None, alone: Reading | None, declared: Convention, seq: str) -> str:
    if c is None:
        on_its_own = "" if alone is None else f" ({_what(alone, None, declared, seq)})"
        return f"follows {seq} under no argument order, transpose or unit{on_its_own}"
    if c == declared_reading(declared):
        return f"follows the declared {declared.seq}"
    return c.describe(declared)


def root_causes(target: Target, reading: TargetReading, families: list[str]) -> list[RootCause]:
    """The causes a target reading of ``target`` names, one object per kind (a kind found in both
    directions alike is one object with direction ``"both"``), then a ``"disagree"`` object when
    compose and decompose follow different readings. ``families``: those the reading explains."""
    declared = target.conv
    per: dict[Direction, dict[str, tuple[Any, str]]] = {}
    for direction in ("compose", "decompose"):
        c = reading.of(direction)
        if c is not None:
            per[direction] = _kinds(c, direction, declared, target.degrees)
    kinds = [k for k in ("convention", "order", "transpose", "degrees") if any(k in v for v in per.values())]
    out: list[RootCause] = []
    for kind in kinds:
        found = {d: v[kind] for d, v in per.items() if kind in v}
        cc = reading.compose
        if cc is not None and len(found) == 2 and found["compose"][0] == found["decompose"][0]:
            both = _kinds(cc, "both", declared, target.degrees)[kind][1]
            detail = found["compose"][1] if kind == "convention" else both
            out.append(RootCause(kind=kind, detail=detail, convention=reading.seq, families=list(families),
                                 seq=declared.seq, direction="both", reading=reading.label))
            continue
        for d, (_, detail) in found.items():
            text = f"{d} {detail}" if kind == "convention" else detail
            out.append(RootCause(kind=kind, detail=text, convention=reading.seq, families=list(families),
                                 seq=declared.seq, direction=d, reading=reading.label))
    has_both = target.compose_fn is not None and target.decompose_fn is not None
    cc, dc = reading.compose, reading.decompose
    if has_both and (cc is None or dc is None or _mapping(cc) != _mapping(dc)):
        out.append(RootCause(
            kind="disagree", convention=None, families=list(families), seq=declared.seq, direction="both",
            reading=reading.label,
            detail=f"compose and decompose disagree (they are not inverses of each other): compose "
                   f"{_what(cc, reading.alone[0], declared, reading.seq)}; decompose "
                   f"{_what(dc, reading.alone[1], declared, reading.seq)}"))
    return out
