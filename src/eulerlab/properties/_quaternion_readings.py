"""Root causes of a quaternion path: the component order it really reads, and its handedness.

Three misreadings explain most failing quaternion code at once. **Layout**: a target that declares
(w, x, y, z) but reads (x, y, z, w) (or the other way round: scipy and Eigen's storage put w last,
most papers and engines first) decomposes every quaternion as another rotation. **Handedness**: a
JPL quaternion (Trawny & Roumeliotis, used in much navigation code) with the same components as a
Hamilton one is the inverse rotation, so a JPL implementation declared as Hamilton answers with
the angles of R^T; its conjugate reads right. **Convention**: the angles are those of another of
the 24 sequences (an engine documenting intrinsic XYZ whose quaternion path is extrinsic xyz).

When a quaternion convention property fails, :func:`name_quaternion_reading` tries the other
readings (the other layout, JPL, both; then each under each other sequence) on a probe of random
rotations through the target's own functions: one call of each function per layout and handedness,
each sequence judged on those answers; the first reading that makes every probe right is the
target's. :func:`relabel_quaternions` wraps the target so that it reads that way (the layout
swapped, the conjugate sent and taken back, the angles judged as the identified sequence's), the
engine re-runs the quaternion group on the wrapper, and :func:`quaternion_root_causes` names the
causes with the families they explain. The implementation is never changed.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Literal

import numpy as np

from .. import _rotations
from ..conventions import SEQUENCES, convention
from ..targets import QUATERNION_LAYOUTS, CallResult, Target
from ._catalogue import ROUND_TRIP_TOL
from ._results import RootCause
from ._root_causes import _kind_word

__all__ = ["QuaternionReading", "QuaternionRelabelled", "name_quaternion_reading", "quaternion_root_causes",
           "relabel_quaternions"]

#: the rows of the probe: random rotations, enough that a reading right on all of them is no chance
PROBE_ROWS = 32


@dataclass(frozen=True, kw_only=True)
class QuaternionReading:
    """How a target's quaternion functions read and write quaternions.

    Attributes:
        layout: the component order they really use, ``"wxyz"`` or ``"xyzw"``.
        jpl: True where they follow the JPL convention (the inverse rotation of Hamilton's for the
            same components).
        seq: the sequence their angles really follow, where it is not the declared one (None: it is).
    """

    layout: str
    jpl: bool = False
    seq: str | None = None

    @property
    def label(self) -> str:
        """In a few words: ``"(x, y, z, w), JPL"``, ``"(w, x, y, z), as xyz"``."""
        words = ["(" + ", ".join(self.layout) + ")", *(["JPL"] if self.jpl else []),
                 *([f"as {self.seq}"] if self.seq else [])]
        return ", ".join(words)


def _conjugate(q: object, layout: str = "xyzw") -> np.ndarray:
    """(..., 4) quaternions in ``layout``, conjugated (the inverse rotation): the vector part negated."""
    sign = np.array([1.0, -1.0, -1.0, -1.0] if layout == "wxyz" else [-1.0, -1.0, -1.0, 1.0])
    out: np.ndarray = np.asarray(q, dtype=float) * sign
    return out


@dataclass(kw_only=True)
class QuaternionRelabelled(Target):
    """A target's quaternion functions read as ``reading`` (the matrix functions left out: the
    re-run is of the quaternion group). Calls go through ``inner`` with the reading's layout, and
    through the conjugate where the reading is JPL.

    Attributes:
        inner: the target as loaded, with the reading's layout.
        reading: how to read it.
    """

    inner: Target
    reading: QuaternionReading

    def from_quaternion(self, quaternions: np.ndarray) -> CallResult:
        """(n, 4) (x, y, z, w) -> (n, k) radians, through the reading."""
        q = np.asarray(quaternions, dtype=float)
        return self.inner.from_quaternion(_conjugate(q) if self.reading.jpl else q)

    def to_quaternion(self, angles: np.ndarray) -> CallResult:
        """(n, k) radians -> (n, 4) (x, y, z, w), through the reading."""
        res = self.inner.to_quaternion(angles)
        return CallResult(_conjugate(res.values), res.errors, res.seconds) if self.reading.jpl else res

    def call_raw(self, which: str, arg: object) -> np.ndarray:
        """As :meth:`Target.call_raw` on ``inner`` (the layout is the reading's already), the
        conjugate taken for a JPL reading (of a copy: what the implementation does to it is its own)."""
        if not self.reading.jpl or which not in ("from_quaternion", "to_quaternion"):
            return self.inner.call_raw(which, arg)
        if which == "to_quaternion":
            return _conjugate(self.inner.call_raw(which, arg), self.reading.layout)
        return self.inner.call_raw(which, _conjugate(arg, self.reading.layout))

    def loader(self) -> tuple[str, str]:
        """(imports, expression) that load this target again, for reproduction snippets."""
        imports = "from eulerlab.properties import QuaternionReading, load_target, relabel_quaternions"
        return imports, f"relabel_quaternions({self.inner.load_expression()}, {self.reading!r})"



def relabel_quaternions(target: Target, reading: QuaternionReading) -> QuaternionRelabelled:
    """``target``'s quaternion functions read as ``reading`` (see :class:`QuaternionRelabelled`).

    Args:
        target: a loaded target with from_quaternion or to_quaternion (in-process or isolated).
        reading: the layout its functions really use, and whether they are JPL's.

    Returns:
        A :class:`QuaternionRelabelled` target that declares ``reading.layout`` (Hamilton's), its
        matrix functions left out.

    Raises:
        ValueError: ``reading.layout`` is not one of ``"wxyz"``, ``"xyzw"``.

    Examples:
        >>> import numpy as np, eulerlab
        >>> from types import SimpleNamespace
        >>> from eulerlab.properties import QuaternionReading, load_target, relabel_quaternions
        >>> last = SimpleNamespace(convention="ZYX", quaternion_layout="wxyz", batched=True,  # w last, in fact
        ...                        from_quaternion=lambda q: eulerlab.decompose_quaternion(q, "ZYX"))
        >>> read = relabel_quaternions(load_target(last), QuaternionReading(layout="xyzw"))
        >>> q = eulerlab.compose_quaternion([[0.3, -0.2, 1.1]], "ZYX")          # (x, y, z, w)
        >>> read.from_quaternion(q).values.round(12).tolist()
        [[0.3, -0.2, 1.1]]
    """
    if reading.layout not in QUATERNION_LAYOUTS:
        raise ValueError(f"unknown quaternion layout {reading.layout!r}; expected one of "
                         f"{', '.join(QUATERNION_LAYOUTS)}")
    if reading.seq is not None and (reading.seq not in SEQUENCES or len(reading.seq) != target.conv.n_axes):
        raise ValueError(f"reading {reading.seq!r}: expected one of the {target.conv.n_axes}-axis sequences, as the "
                         f"target's {target.seq}")
    inner = dataclasses.replace(target, quaternion_layout=reading.layout)
    conv = target.conv if reading.seq is None or reading.seq == target.seq else convention(reading.seq)
    seq_changed = conv is not target.conv
    # the calls go to inner as declared; the answers are judged as the reading's sequence's, in its
    # canonical box (the declared ranges are the declared sequence's)
    return QuaternionRelabelled(name=target.name, conv=conv,
                                compose_fn=None, decompose_fn=None, from_quaternion_fn=target.from_quaternion_fn,
                                to_quaternion_fn=target.to_quaternion_fn, quaternion_layout=reading.layout,
                                degrees=target.degrees, batched=target.batched,
                                ranges=None if seq_changed else target.ranges, seq_fixed=True, worker=target.worker,
                                inner=inner, reading=reading)


@dataclass(frozen=True)
class _Answers:
    """What a target's quaternion functions answered on the probe: ``q`` (n, 4) unit quaternions,
    (x, y, z, w), and ``angles`` (n, 3) radians, sent; ``from_q`` and ``to_q`` the answers (None for a
    function the target lacks); ``spoiled`` where an answer was not finite (or a zero quaternion),
    which no reading makes right."""

    q: np.ndarray
    angles: np.ndarray
    from_q: np.ndarray | None
    to_q: np.ndarray | None
    spoiled: bool

    def right_as(self, seq: str) -> bool:
        """True when every answer is right (within the round-trip tolerance) as ``seq``'s angles."""
        conv = convention(seq)
        if self.spoiled:
            return False
        if self.from_q is not None:
            err = np.max(np.abs(_rotations.compose(self.from_q, conv) - _rotations.quaternion_to_matrix(self.q)),
                         axis=(1, 2))
            if not np.all(err <= ROUND_TRIP_TOL):
                return False
        if self.to_q is not None:
            err = np.max(np.abs(_rotations.quaternion_to_matrix(self.to_q) - _rotations.compose(self.angles, conv)),
                         axis=(1, 2))
            if not np.all(err <= ROUND_TRIP_TOL):
                return False
        return True


def _answers(target: Target, q: np.ndarray, angles: np.ndarray) -> _Answers:
    """One call of each of ``target``'s quaternion functions on the probe (NaN and refusals spoil it)."""
    from_q = None if target.from_quaternion_fn is None else target.from_quaternion(q).values
    to_q = None if target.to_quaternion_fn is None else target.to_quaternion(angles).values
    spoiled = (from_q is not None and not np.isfinite(from_q).all()) or (
        to_q is not None and not (np.isfinite(to_q).all() and np.all(np.linalg.norm(to_q, axis=1) > 0)))
    return _Answers(q=q, angles=angles, from_q=from_q, to_q=to_q, spoiled=spoiled)


def name_quaternion_reading(target: Target, rng: np.random.Generator) -> QuaternionReading | None:
    """The reading of ``target``'s quaternion functions that makes them right on a probe of random
    rotations, where it is not the declared one (None: the declared reading is right, or none of the
    others is: the failures are not a misreading). The fewest changes first: the layout, the
    handedness, both; then each of those under each other sequence (intrinsic before extrinsic, as
    :data:`~eulerlab.conventions.SEQUENCES` lists them)."""
    declared = target.quaternion_layout
    if declared is None or target.conv.n_axes != 3:
        return None
    other = next(x for x in QUATERNION_LAYOUTS if x != declared)
    q = rng.standard_normal((PROBE_ROWS, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    angles = rng.uniform(-np.pi, np.pi, (PROBE_ROWS, 3))
    readings = [QuaternionReading(layout=layout, jpl=jpl) for jpl in (False, True) for layout in (declared, other)]
    answers = []
    for reading in readings:  # the declared reading first: right there, it is no misreading
        said = _answers(target if reading == readings[0] else relabel_quaternions(target, reading), q, angles)
        if said.right_as(target.seq):
            return None if reading == readings[0] else reading
        answers.append(said)
    others = [s for s in SEQUENCES if len(s) == 3 and s != target.seq]
    for reading, said in zip(readings, answers):
        seq = next((s for s in others if said.right_as(s)), None)
        if seq is not None:
            return dataclasses.replace(reading, seq=seq)
    return None


def quaternion_root_causes(target: Target, reading: QuaternionReading, families: list[str]) -> list[RootCause]:
    """The causes ``reading`` names on ``target`` (one per kind: ``"layout"``, ``"handedness"``),
    each with the ``families`` the re-run under the reading explains."""
    direction: Literal["both", "from_quaternion", "to_quaternion"] = "both"
    if target.from_quaternion_fn is None or target.to_quaternion_fn is None:
        direction = "from_quaternion" if target.from_quaternion_fn is not None else "to_quaternion"
    out = []
    if reading.seq is not None and reading.seq != target.seq:
        found, conv = convention(reading.seq), target.conv
        subject = {"both": "the quaternion functions", "from_quaternion": "from_quaternion",
                   "to_quaternion": "to_quaternion"}[direction]
        out.append(RootCause(
            kind="convention", convention=reading.seq, families=list(families), seq=target.seq, direction=direction,
            reading=reading.label,
            detail=f"{subject} {'implement' if direction == 'both' else 'implements'} {_kind_word(found)} "
                   f"{reading.seq}, not {_kind_word(conv)} {target.seq}"))
    declared = target.quaternion_layout or ""
    if reading.layout != declared:
        out.append(RootCause(
            kind="layout", convention=reading.seq or target.seq, families=list(families), seq=target.seq,
            direction=direction, reading=reading.label,
            detail=f"reads (and writes) quaternions as ({', '.join(reading.layout)}), not the declared "
                   f"({', '.join(declared)}): declare {_declaration(target, reading.layout)}"))
    if reading.jpl:
        out.append(RootCause(
            kind="handedness", convention=reading.seq or target.seq, families=list(families), seq=target.seq,
            direction=direction, reading=reading.label,
            detail="JPL quaternions: with the same components they are the inverse rotation of Hamilton's "
                   "(every answer is that of R^T); conjugate them, or declare them as JPL's inverse"))
    return out


def _declaration(target: Target, layout: str) -> str:
    """How ``target`` declares ``layout``: its option, hello field or attribute."""
    if target.name.startswith("lib:"):
        return f"--quaternion-layout {layout}"
    if target.name.startswith("exec:"):
        return f"quaternion_layout={layout} in its hello"
    return f"quaternion_layout = {layout!r}"
