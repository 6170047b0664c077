"""Name the convention of paired data: rotations logged beside the angles they came from.

Sensor logs and exported files often hold rotations (matrices or quaternions) and Euler angles
side by side with no word on the convention. :func:`identify` searches every convention that could
link them and keeps each one that reproduces the rotations from the angles:

* the sequence: the 24 three-axis sequences (3 angle columns), the 12 two-axis ones (2 columns) or
  the 6 one-axis ones (1 column), intrinsic (``"ZYX"``) or extrinsic (``"xyz"``);
* the order of the angle columns (``a1, a2, a3`` are the columns as given; the order says which
  column feeds which rotation of the sequence);
* the unit: radians, degrees, or radians scaled by pi/180 once too often;
* transposed or not (a passive rotation, a column-major matrix, a conjugated quaternion);
* for quaternions the layout (``wxyz`` or ``xyzw``); q and -q are the same rotation, so the sign
  of each row is free.

Each candidate is a :class:`~eulerlab._readings.Reading` (the model the property engine's root
causes use for implementations) with the rows it fits. Intrinsic ``"ABC"`` on the columns (p0,
p1, p2) and extrinsic ``"cba"`` on (p2, p1, p0) are the same rotations for every input: both are
listed, and each says which is its twin (:attr:`Candidate.twin`).

The residual of a row is the rotation angle (radians) between the row's rotation and the
candidate's; a candidate fits a row when it is at most ``tol``. Without ``tol`` it is inferred from
what the data carry (:func:`_inferred_tol`): the digits the values were written with (a log of 7
significant digits, or of 4 decimals), float32 storage, and the matrices' own orthonormality give
the rounding a row can hold; the tolerance is twice that, and at least 1e-6. The lock does not enter:
the residual is measured between rotations, and a rotation moves by at most the sum of its angles'
errors (it is the angles, not the rotation, that the lock makes ill-conditioned). Candidates are compared in
quaternion space in blocks of rows (numpy, no Python loop over rows): 1e5 rows x 864 candidates
(x 2 layouts for quaternions) take about half a second on one core, a few seconds when every
candidate fits every row (all angles zero).

:func:`identify` is exported at the top level as ``eulerlab.identify``.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _args
from ._json import JsonObject, strict_object
from ._readings import LAYOUTS, UNIT_SCALES, UNITS, Reading, readings
from ._rotations import matrix_to_quaternion
from ._validation import NONFINITE, NOT_ORTHOGONAL, REFLECTION, matrix_status
from .conventions import convention

__all__ = ["LAYOUTS", "BadRows", "Candidate", "Identification", "identify"]

Ranges = tuple[tuple[int, int], ...]
Source = Literal["matrices", "quaternions"]

#: Rows per block: a multiple of 8 (the fit masks are stored packed, 8 rows a byte).
_BLOCK = 4096
#: A candidate that fits every row is *weaker* when its worst residual exceeds both this many times
#: the best candidate's and :data:`_EXACT` (below it residuals are rounding, not evidence).
_RATIO = 100.0
_EXACT = 1e-12
#: The least tolerance :func:`identify` infers: below it rounding is no evidence either way.
_TOL_FLOOR = 1e-6
#: The largest departure from orthonormality that an inferred tolerance takes for rounding.
_ROUNDING_AT_MOST = 1e-3
#: At most this many row ranges are spelled out in a sentence; the rest are counted.
_SHOWN_RANGES = 6
#: At most this many parts in the account of a log that no single convention explains.
_COVER_PARTS = 4
_CONJ = np.array([[1.0], [-1.0], [-1.0], [-1.0]])  # conjugates (4, m) wxyz columns


@dataclass(frozen=True, kw_only=True)
class BadRows:
    """Rows that could not be checked, and why (``reason``): angles or rotation not finite, a
    reflection, a matrix that is not orthonormal within ``tol``, a zero quaternion."""

    reason: str
    rows: Ranges

    @property
    def count(self) -> int:
        """The number of rows."""
        return _count(self.rows)


@dataclass(frozen=True, kw_only=True)
class Candidate:
    """A reading of the data that reproduces the rotations from the angles on ``n_fitted`` rows.

    Attributes:
        reading: the convention: sequence, order of the angle columns (0-based: the columns
            feeding the sequence's first, second, third angle), unit, transposed or not, and the
            quaternion layout (None for matrices). :attr:`seq`, :attr:`order`, :attr:`unit`,
            :attr:`transposed` and :attr:`layout` are its fields.
        worst_residual: the largest rotation angle (radians) between a fitted row's rotation and
            the candidate's, <= ``tol``.
        n_fitted: the rows it fits; ``n_rows``: all rows of the data.
        fitted, missed: the rows it fits and the rows it does not, as inclusive (first, last) ranges.
        weaker: it fits these rows within ``tol`` but its worst residual is far above the best
            candidate's that fits as many rows (see :meth:`describe`).
    """

    reading: Reading
    worst_residual: float
    n_fitted: int
    n_rows: int
    fitted: Ranges
    missed: Ranges
    weaker: bool = False
    best_residual: float = field(default=0.0, repr=False)  # the best candidate's, for describe()

    @property
    def seq(self) -> str:
        """The sequence (``"ZYX"`` intrinsic, ``"xyz"`` extrinsic, 1 to 3 axes)."""
        return self.reading.seq

    @property
    def order(self) -> tuple[int, ...]:
        """0-based angle columns feeding the sequence's first, second, third angle."""
        return self.reading.order

    @property
    def unit(self) -> str:
        """``"radians"``, ``"degrees"`` or ``"radians read as degrees"`` (numbers that are radians
        times pi/180); :attr:`scale` turns them into radians."""
        return self.reading.unit

    @property
    def transposed(self) -> bool:
        """The rotations are the transpose of the composed matrices (a passive rotation, a
        column-major matrix or a conjugated quaternion)."""
        return self.reading.transposed

    @property
    def layout(self) -> str | None:
        """``"wxyz"`` or ``"xyzw"`` for quaternion data, None for matrices."""
        return self.reading.layout

    @property
    def scale(self) -> float:
        """The factor that turns the given angles into radians."""
        return self.reading.scale

    @property
    def intrinsic(self) -> bool:
        """True for an intrinsic sequence (upper case)."""
        return convention(self.seq).intrinsic

    @property
    def fits_all(self) -> bool:
        """True when it fits every row."""
        return self.n_fitted == self.n_rows

    @property
    def twin(self) -> tuple[str, tuple[int, ...]]:
        """(seq, order) of the same rotations spelled in the other kind: intrinsic ``"ABC"`` on
        columns (p0, p1, p2) is extrinsic ``"cba"`` on (p2, p1, p0)."""
        other = self.reading.counterpart()
        return other.seq, other.order

    def compose(self, angles: ArrayLike) -> NDArray[np.float64]:
        """(n, 3, 3): the rotation matrices this candidate makes of ``angles`` (n, number of axes)."""
        return self.reading.compose(_args.real_array("angles", angles, (len(self.order),), ndim=(2,)))

    @property
    def label(self) -> str:
        """A phrase naming the convention, e.g. ``intrinsic ZYX with the angles in the order (a3, a2, a1),
        in degrees``."""
        return _label(self.reading)

    def describe(self) -> str:
        """A sentence: the convention, the rows it fits, its worst residual, its twin, and why it
        is weaker when it is."""
        if self.fits_all:
            rows = f"fits {_all(self.n_rows)}"
        else:
            rows = f"fits {self.n_fitted} of {self.n_rows} rows (misses {_rows_text(self.missed)})"
        text = (f"{self.label}: {rows}, worst residual {self.worst_residual:.2g} rad; the same rotations as "
                f"{_label(self.reading.counterpart())}")
        if self.weaker:
            text += (f". Weaker: its worst residual is {self.worst_residual / max(self.best_residual, 1e-300):.2g} "
                     f"times the best candidate's ({self.best_residual:.2g} rad); it fits only because the "
                     "difference stays within the tolerance")
        return text


def _label(r: Reading) -> str:
    """The reading as data identification words it: the unit always, "conjugated" for quaternions,
    the layout."""
    text = Reading(seq=r.seq, order=r.order).phrase
    if r.transposed:
        text += " conjugated (the inverse rotation: passive, or JPL-style)" if r.layout else (
            " transposed (a passive rotation, or the matrix stored column-major)")
    text += {"radians": ", in radians", "degrees": ", in degrees",
             "radians read as degrees": ", in radians scaled by pi/180 (converted to radians twice?)"}[r.unit]
    if r.layout:
        text += f", quaternions stored {', '.join(r.layout)}"
    return text


@dataclass(frozen=True, kw_only=True)
class Identification:
    """What :func:`identify` found.

    Attributes:
        source: ``"matrices"`` or ``"quaternions"``.
        n_rows: rows of the data; ``n_axes``: angle columns (1 to 3); ``tol``: radians.
        tol_why: where ``tol`` came from: ``"given"``, or the inference from the data's precision
            (``"inferred: the angles are written with 7 significant digits ..."``).
        candidates: every candidate that fits at least one row: those that fit every row first,
            then by rows fitted; within that, plausible before weaker, the simplest (columns in
            order, not transposed, radians) first; twins next to each other.
        unmatched: the checkable rows that fit no candidate (glitches, or another convention).
        bad: rows that could not be checked (never dropped silently), per reason.
        ambiguous: rows that more than one distinct convention fits (twins count once): at the
            gimbal lock, zero angles, equal columns... These rows cannot tell those conventions apart.
        cover: (index into ``candidates``, rows) pairs: the convention that fits most rows, then
            the one that fits most of the rest, ... (up to 4): the account of a log that mixes
            conventions.
        notes: warnings: normalised quaternions, weaker candidates, why several conventions fit.
    """

    source: Source
    n_rows: int
    n_axes: int
    tol: float
    tol_why: str
    candidates: tuple[Candidate, ...]
    unmatched: Ranges
    bad: tuple[BadRows, ...]
    ambiguous: Ranges
    cover: tuple[tuple[int, Ranges], ...]
    notes: tuple[str, ...]

    @property
    def complete(self) -> tuple[Candidate, ...]:
        """The candidates that fit every row."""
        return tuple(c for c in self.candidates if c.fits_all)

    @property
    def fits_all(self) -> bool:
        """True when at least one candidate fits every row."""
        return bool(self.complete)

    def summary(self) -> list[str]:
        """Sentences saying what fits which rows, e.g. ``rows 120-139 fit none of the candidates;
        rows 0-119 and 140-499 fit intrinsic ZYX, in radians``."""
        lines = []
        complete = self.complete
        strong = [c for c in complete if c.intrinsic and not c.weaker]  # one of each twin pair
        weak = [c for c in complete if c.intrinsic and c.weaker]
        tol = f"(tol {self.tol:.3g} rad)"
        if len(strong) == 1:
            lines.append(f"{complete[0].label} fits {_all(self.n_rows)} {tol}")
        elif strong:
            lines.append(f"{len(strong)} distinct conventions fit {_all(self.n_rows)} {tol} and no row tells them "
                         f"apart; the simplest: {complete[0].label}")
        else:
            lines.append(f"no candidate fits {_all(self.n_rows)} {tol}")
            for k, (index, rows) in enumerate(self.cover):
                c = self.candidates[index]
                if k == 0:
                    lines.append(f"{_rows_text(c.fitted)} fit {c.label}")
                else:
                    lines.append(f"{_rows_text(rows)} (of the rest) fit {c.label}")
        if weak:
            lines.append(f"{len(weak)} more convention{'s fit' if len(weak) > 1 else ' fits'} all rows only within "
                         "the tolerance, with residuals far above the best (listed last, marked weaker)")
        if self.unmatched:
            lines.append(f"{_rows_text(self.unmatched)} fit none of the candidates")
        for b in self.bad:
            lines.append(f"{_rows_text(b.rows)} could not be checked: {b.reason}")
        if self.tol_why != "given":
            lines.append(f"tol {self.tol:.3g} rad, {self.tol_why}")
        if self.ambiguous and len(strong) == 1:
            lines.append(f"{_rows_text(self.ambiguous)} also fit other conventions (special angles: a zero, equal "
                         "columns, the gimbal lock...); the other rows rule those out")
        elif self.ambiguous and not strong:
            lines.append(f"{_rows_text(self.ambiguous)} fit more than one distinct convention, so they cannot tell "
                         "those apart")
        return lines

    def to_json(self) -> JsonObject:
        """Everything as strict-JSON-ready data (lists, numbers, strings; no NaN); ranges are
        inclusive [first, last] pairs, ``order`` 0-based columns."""

        def ranges(r: Ranges) -> list[list[int]]:
            return [[a, b] for a, b in r]

        data = strict_object({
            "source": self.source, "rows": self.n_rows, "axes": self.n_axes, "tol": self.tol, "tol_why": self.tol_why,
            "fits_all": self.fits_all,
            "candidates": [{
                "seq": c.seq, "intrinsic": c.intrinsic, "order": list(c.order), "unit": c.unit, "scale": c.scale,
                "transposed": c.transposed, "layout": c.layout, "worst_residual": c.worst_residual,
                "rows_fitted": c.n_fitted, "fits_all": c.fits_all, "fitted": ranges(c.fitted),
                "missed": ranges(c.missed), "weaker": c.weaker,
                "twin": {"seq": c.twin[0], "order": list(c.twin[1])}, "description": c.describe(),
            } for c in self.candidates],
            "unmatched": ranges(self.unmatched),
            "bad": [{"reason": b.reason, "rows": ranges(b.rows), "count": b.count} for b in self.bad],
            "ambiguous": ranges(self.ambiguous),
            "cover": [{"candidate": i, "rows": ranges(r)} for i, r in self.cover],
            "summary": self.summary(),
            "notes": list(self.notes),
        })
        return data


# ------------------------------------------------------------------------------------- ranges
def _ranges(mask: np.ndarray) -> Ranges:
    """Inclusive (first, last) runs of True in a boolean array."""
    m = np.concatenate([[False], np.asarray(mask, dtype=bool), [False]])
    edges = np.flatnonzero(m[1:] != m[:-1])
    return tuple((int(a), int(b) - 1) for a, b in zip(edges[::2], edges[1::2], strict=True))


def _all(n: int) -> str:
    return f"all {n} rows" if n != 1 else "the one row"


def _count(r: Ranges) -> int:
    return sum(b - a + 1 for a, b in r)


def _rows_text(r: Ranges) -> str:
    """``row 5``, ``rows 0-119 and 140-499``, ``rows 1, 3, 5-9, ... and 40 more ranges (95 rows)``."""
    parts = [str(a) if a == b else f"{a}-{b}" for a, b in r[:_SHOWN_RANGES]]
    word = "row" if _count(r) == 1 else "rows"
    if len(r) > _SHOWN_RANGES:
        return f"{word} {', '.join(parts)} and {len(r) - _SHOWN_RANGES} more ranges ({_count(r)} rows)"
    if len(parts) == 1:
        return f"{word} {parts[0]}"
    return f"{word} {', '.join(parts[:-1])} and {parts[-1]}"


# -------------------------------------------------------------------------------------- input
def _inputs(angles: ArrayLike, matrices: ArrayLike | None, quaternions: ArrayLike | None, tol: float | None
            ) -> tuple[np.ndarray, np.ndarray, Source, float | None]:
    if (matrices is None) == (quaternions is None):
        raise ValueError("give exactly one of matrices= and quaternions= (the rotations paired with the angles), "
                         f"got {'both' if matrices is not None else 'neither'}")
    tol = None if tol is None else _args.tolerance("tol", tol, zero=False)
    a = _args.real_array("angles", angles, ndim=(1, 2)).astype(np.float64, copy=False)
    if a.ndim == 1:
        a = a[:, None]
    if a.shape[1] not in (1, 2, 3):
        raise ValueError(f"angles must have 1, 2 or 3 columns (one per axis), got shape {a.shape}")
    if matrices is not None:
        r = _args.real_array("matrices", matrices, ndim=(2, 3)).astype(np.float64, copy=False)
        if r.ndim == 2 and r.shape[1] == 9:
            r = r.reshape(-1, 3, 3)
        if r.ndim != 3 or r.shape[1:] != (3, 3):
            raise ValueError(f"matrices must have shape (n, 3, 3) or (n, 9), got shape {r.shape}")
        source: Source = "matrices"
    else:
        r = _args.real_array("quaternions", quaternions, (4,), ndim=(2,)).astype(np.float64, copy=False)
        source = "quaternions"
    if len(a) != len(r):
        raise ValueError(f"{len(r)} rows of {source} but {len(a)} rows of angles; expected one angle row per "
                         "rotation")
    if len(a) == 0:
        raise ValueError("no rows: expected at least one row of angles and rotations")
    return a, r, source, tol


def _precision(x: np.ndarray) -> tuple[str, float]:
    """How the finite values of ``x`` were stored, and the largest rounding error that leaves a value:
    ``("7 significant digits", 5e-08)``, ``("4 decimals", 5e-05)``, ``("float32", ...)`` or
    ``("full float64 precision", ...)``. Written digits are read back from the values (a float parsed
    from ``"0.1234567"`` prints again in 7 digits): the fewest significant digits, or decimals, that
    give every value back is the format's; where both do, the larger error counts. At most 1,024
    values, spread over ``x``, are read."""
    v = x[np.isfinite(x) & (x != 0)].ravel()
    if not v.size:
        return "only zeros", 0.0
    v = v[np.linspace(0, v.size - 1, min(v.size, 1024)).astype(int)]
    exponent = np.floor(np.log10(np.abs(v)))
    found: list[tuple[float, str]] = []  # decimals first: a tie (values of one magnitude) reads as decimals
    decimals = _fewest(v, "f", range(16))
    if decimals is not None:
        found.append((0.5 * 10.0**-decimals, f"{decimals} decimals"))
    significant = _fewest(v, "g", range(1, 16))
    if significant is not None:
        found.append((float(np.max(0.5 * 10.0 ** (exponent - significant + 1))), f"{significant} significant digits"))
    if found:
        error, kind = max(found, key=lambda item: item[0])  # the first of the largest
        return kind, error
    if np.array_equal(v, v.astype(np.float32)):
        return "float32", float(np.max(np.abs(v))) * 2.0**-24
    return "full float64 precision", float(np.max(np.abs(v))) * 2.0**-53


def _fewest(v: np.ndarray, kind: str, counts: range) -> int | None:
    """The fewest digits (of ``format``'s kind ``"g"`` or ``"f"``) that give every value of ``v`` back."""
    values = v.tolist()
    for n in counts:
        if all(float(format(value, f".{n}{kind}")) == value for value in values):
            return n
    return None


def _inferred_tol(a: np.ndarray, r: np.ndarray, source: Source) -> tuple[float, str]:
    """The tolerance the data's own precision calls for, and why: twice the rounding a row can carry
    (each angle's rounding moves the rotation by at most as much, in radians; a matrix entry's by
    about 3x; plus the median matrix's departure from orthonormality, which catches matrices computed
    in float32 and written in full), at least :data:`_TOL_FLOOR`. Rows with NaN or inf are left out;
    glitched rows do not loosen it (the median row counts, and only up to :data:`_ROUNDING_AT_MOST`)."""
    finite = np.isfinite(a).all(axis=1) & np.isfinite(r.reshape(len(r), -1)).all(axis=1)
    a, r = a[finite], r[finite]
    angle_kind, angle_err = _precision(a)
    rot_kind, rot_err = _precision(r)
    degrees = a.size > 0 and float(np.max(np.abs(a))) > 2 * math.pi + 1e-9  # beyond a turn: degrees
    angle_rad = angle_err * (math.pi / 180 if degrees else 1.0)
    off, what = 0.0, ""
    if source == "matrices" and len(r):  # (a quaternion's norm does not count: it is normalised away)
        _, _, dev = matrix_status(np, r.reshape(-1, 3, 3), _ROUNDING_AT_MOST)
        median = float(np.median(np.asarray(dev)))
        if median <= _ROUNDING_AT_MOST:  # beyond it no rounding: those rows are refused as not orthonormal
            off, what = median, f", max |R R^T - I| {median:.2g} in half the rows"
    rounding = a.shape[1] * angle_rad + 3 * rot_err + off
    tol = max(_TOL_FLOOR, 2 * rounding)
    unit = "deg" if degrees else "rad"
    why = (f"inferred: the angles are written with {angle_kind} (up to {angle_err:.2g} {unit} each), the {source} "
           f"with {rot_kind} (up to {rot_err:.2g} per entry{what}): a row can carry {rounding:.2g} rad of "
           "rounding; the tolerance is " + ("twice that" if tol > _TOL_FLOOR else f"the least, {_TOL_FLOOR:g}"))
    return tol, why


def _checked(a: np.ndarray, r: np.ndarray, source: Source, tol: float
             ) -> tuple[np.ndarray, list[np.ndarray], list[BadRows], list[str]]:
    """(good rows mask, data quaternions (n, 4) wxyz per layout, bad rows, notes); bad rows get the
    identity so that the blocks stay rectangular (they are masked out of every fit)."""
    n = len(a)
    good = np.ones(n, dtype=bool)
    bad: list[BadRows] = []
    notes: list[str] = []

    def flag(mask: np.ndarray, reason: str) -> None:
        nonlocal good
        if mask.any():
            bad.append(BadRows(reason=reason, rows=_ranges(mask)))
            good &= ~mask

    flag(~np.isfinite(a).all(axis=1), "the angles hold NaN or inf")
    if source == "matrices":
        status, _, dev = (np.asarray(x) for x in matrix_status(np, r, tol))
        flag(status == NONFINITE, "the matrix holds NaN or inf")
        flag(status == REFLECTION, "the matrix is a reflection (det < 0), not a rotation")
        off = status == NOT_ORTHOGONAL
        if off.any():
            flag(off, f"the matrix is not orthonormal within tol {tol:g} (max |R R^T - I| up to "
                      f"{float(np.max(dev[off])):.2g}; rounded data needs a larger tol)")
        m = np.where(good[:, None, None], r, np.eye(3))
        quats = [matrix_to_quaternion(m, scalar_first=True, invalid="nan", tol=1.0)]
    else:
        finite = np.isfinite(r).all(axis=1)
        flag(~finite, "the quaternion holds NaN or inf")
        norm = np.linalg.norm(np.where(finite[:, None], r, 0.0), axis=1)
        flag(finite & (norm == 0), "the quaternion is zero")
        off = good & (np.abs(norm - 1) > tol)
        if off.any():
            notes.append(f"{_rows_text(_ranges(off))}: the quaternion's norm is off 1 by up to "
                         f"{float(np.max(np.abs(norm[off] - 1))):.2g} (more than tol); normalised")
        q = np.where(good[:, None], r / np.where(good, norm, 1.0)[:, None], [1.0, 0.0, 0.0, 0.0])
        quats = [q, q[:, [3, 0, 1, 2]]]  # wxyz as stored, and xyzw read as wxyz
    return good, quats, bad, notes


# ------------------------------------------------------------------------------------- search
def _times_axis(q: tuple[np.ndarray, ...], c: np.ndarray, s: np.ndarray, axis: int) -> tuple[np.ndarray, ...]:
    """q * (c, s e_axis): the Hamilton product with an elementary rotation about ``axis``."""
    w, v = q[0], list(q[1:])
    i, j, k = axis, (axis + 1) % 3, (axis + 2) % 3
    out = [np.empty(0)] * 3
    out[i] = c * v[i] + s * w
    out[j] = c * v[j] + s * v[k]
    out[k] = c * v[k] - s * v[j]
    return (w * c - s * v[i], *out)


def _pair(a: int, ca: np.ndarray, sa: np.ndarray, b: int, cb: np.ndarray, sb: np.ndarray) -> tuple[np.ndarray, ...]:
    """(ca, sa e_a) * (cb, sb e_b) for a != b: e_a x e_b = +-e_c."""
    c = 3 - a - b
    v = [np.empty(0)] * 3
    v[a] = sa * cb
    v[b] = ca * sb
    v[c] = sa * sb if (b - a) % 3 == 1 else -(sa * sb)
    return (ca * cb, *v)


@dataclass
class _Fit:
    """The accumulated fit of one computed candidate (an intrinsic sequence, an order, a unit, a
    layout, transposed or not) over the blocks."""

    mask: np.ndarray  # packed bits, one per row
    count: int = 0
    worst: float = 0.0


def _search(a: np.ndarray, quats: list[np.ndarray], good: np.ndarray, tol: float
            ) -> tuple[dict[tuple[str, tuple[int, ...], str, int, bool], _Fit], np.ndarray]:
    """The fits of every intrinsic candidate (seq, order, unit, layout index, transposed) with at
    least one fitted row, and the number of distinct candidates fitting each row."""
    n, k = a.shape
    seqs = sorted({r.seq for r in readings(k) if r.seq.isupper()})
    orders = list(itertools.permutations(range(k)))
    # |q_data . q_cand| >= cos(tol / 2) is a fit; the screen leaves room for the dot's rounding,
    # the exact angle then decides (atan2 of the difference and the sum: accurate at any size)
    screen = math.cos(min(tol, math.pi) / 2) - 1e-14
    fits: dict[tuple[str, tuple[int, ...], str, int, bool], _Fit] = {}
    per_row = np.zeros(n, dtype=np.int32)
    nbytes = (n + 7) // 8
    for start in range(0, n, _BLOCK):
        stop = min(n, start + _BLOCK)
        ok = good[start:stop]
        half = {(j, u): a[start:stop, j] * (0.5 * scale) for j in range(k) for u, scale in UNIT_SCALES.items()}
        cs = {key: (np.cos(h), np.sin(h)) for key, h in half.items()}
        data = [q[start:stop].T for q in quats]  # (4, m) wxyz per layout
        pairs: dict[tuple[int, int, int, int, str], tuple[np.ndarray, ...]] = {}
        for seq in seqs:
            axes = ["XYZ".index(ch) for ch in seq]
            for order in orders:
                for u in UNIT_SCALES:
                    f = [cs[(order[i], u)] for i in range(k)]
                    if k == 1:
                        qc: tuple[np.ndarray, ...] = _pair_one(axes[0], *f[0])
                    else:
                        key = (axes[0], axes[1], order[0], order[1], u)
                        if key not in pairs:
                            pairs[key] = _pair(axes[0], *f[0], axes[1], *f[1])
                        qc = pairs[key] if k == 2 else _times_axis(pairs[key], *f[2], axes[2])
                    for li, d in enumerate(data):
                        ww = d[0] * qc[0]
                        vv = d[1] * qc[1] + d[2] * qc[2] + d[3] * qc[3]
                        for transposed, dot in ((False, ww + vv), (True, ww - vv)):
                            near = np.abs(dot) >= screen
                            near &= ok
                            if not near.any():
                                continue
                            idx = np.flatnonzero(near)
                            sign = np.where(dot[idx] < 0, -1.0, 1.0)
                            dd = d[:, idx] * _CONJ if transposed else d[:, idx]
                            cq = np.stack([x[idx] for x in qc]) * sign
                            angle = 2 * np.arctan2(np.linalg.norm(dd - cq, axis=0), np.linalg.norm(dd + cq, axis=0))
                            hit = angle <= tol
                            if not hit.any():
                                continue
                            rows = idx[hit]
                            fk = (seq, order, u, li, transposed)
                            fit = fits.get(fk)
                            if fit is None:
                                fit = fits[fk] = _Fit(np.zeros(nbytes, dtype=np.uint8))
                            block = np.zeros(stop - start, dtype=bool)
                            block[rows] = True
                            fit.mask[start // 8: start // 8 + (stop - start + 7) // 8] = np.packbits(block)
                            fit.count += len(rows)
                            fit.worst = max(fit.worst, float(np.max(angle[hit])))
                            per_row[start + rows] += 1
    return fits, per_row


def _pair_one(axis: int, c: np.ndarray, s: np.ndarray) -> tuple[np.ndarray, ...]:
    v = [np.zeros_like(c) for _ in range(3)]
    v[axis] = s
    return (c, *v)


# ---------------------------------------------------------------------------------------- api
def identify(angles: ArrayLike, *, matrices: ArrayLike | None = None, quaternions: ArrayLike | None = None,
             tol: float | None = None) -> Identification:
    """Every convention that turns ``angles`` into the paired rotations, row by row.

    Args:
        angles: (n, k) angles, k = 1 to 3 columns (a 1-d array is one column), in the unit the
            file used (radians and degrees are both searched).
        matrices: (n, 3, 3) or (n, 9) rotation matrices (row-major); or
        quaternions: (n, 4) quaternions, scalar first or last (both are searched), any sign per
            row; not of norm 1 within ``tol``: normalised, with a note.
        tol: the largest rotation angle (radians) between a row's rotation and a candidate's for
            the candidate to fit the row; also the orthonormality limit of the matrices
            (max |R R^T - I|). None (the default): inferred from the data's own precision (the
            digits written, float32 storage, the matrices' orthonormality: see the module
            docstring), at least 1e-6; :attr:`Identification.tol_why` says how.

    Returns:
        An :class:`Identification`: the candidates (those that fit every row first), the rows that
        fit none, the rows that could not be checked, the rows several conventions fit.

    Raises:
        ValueError: both or neither of ``matrices`` / ``quaternions``; different row counts
            (naming both); wrong shapes or dtypes; ``tol`` not a positive finite number.

    Examples:
        >>> import numpy as np, eulerlab
        >>> angles = np.random.default_rng(1).uniform(-1, 1, (20, 3))
        >>> found = eulerlab.identify(angles, matrices=eulerlab.compose(angles, "xyz"))
        >>> [(c.reading.seq, c.reading.order, c.n_fitted) for c in found.candidates]   # xyz is ZYX read backwards
        [('xyz', (0, 1, 2), 20), ('ZYX', (2, 1, 0), 20)]
    """
    a, r, source, given = _inputs(angles, matrices, quaternions, tol)
    tol, why = (given, "given") if given is not None else _inferred_tol(a, r, source)
    n, k = a.shape
    good, quats, bad, notes = _checked(a, r, source, tol)
    fits, per_row = _search(np.where(good[:, None], a, 0.0), quats, good, tol)
    layouts: list[str | None] = list(LAYOUTS) if source == "quaternions" else [None]
    found: list[tuple[Candidate, np.ndarray, tuple[Any, ...]]] = []
    for (seq, order, unit, li, transposed), fit in fits.items():
        mask = np.unpackbits(fit.mask, count=n).astype(bool)
        fitted, missed = _ranges(mask), _ranges(~mask)
        reading = Reading(seq=seq, order=order, unit=unit, transposed=transposed, layout=layouts[li])
        for spelled in (reading, reading.counterpart()):
            c = Candidate(reading=spelled, worst_residual=fit.worst, n_fitted=fit.count, n_rows=n, fitted=fitted,
                          missed=missed)
            found.append((c, fit.mask, _simplicity(seq, order, unit, transposed, li) + (spelled.seq != seq,)))
    found = _rank(found)
    candidates = tuple(c for c, _, _ in found)
    masks = [m for _, m, _ in found]
    unmatched = _ranges(good & (per_row == 0))
    ambiguous = _ranges(per_row >= 2)
    cover = _cover(masks, np.packbits(good), n)
    notes += _notes(candidates, a, good, per_row, tol)
    return Identification(source=source, n_rows=n, n_axes=k, tol=tol, tol_why=why, candidates=candidates,
                          unmatched=unmatched, bad=tuple(bad), ambiguous=ambiguous, cover=cover, notes=tuple(notes))


def _simplicity(seq: str, order: tuple[int, ...], unit: str, transposed: bool, li: int) -> tuple[Any, ...]:
    """Sort key of a twin pair: columns in order (in either spelling), not transposed, radians,
    degrees, the first layout; then the sequence."""
    identity = tuple(range(len(order)))
    return (order != identity and tuple(reversed(order)) != identity, transposed, UNITS.index(unit), li, seq, order)


def _rank(found: list[tuple[Candidate, np.ndarray, tuple[Any, ...]]]
          ) -> list[tuple[Candidate, np.ndarray, tuple[Any, ...]]]:
    """Most rows fitted first; among as many rows, weaker after plausible, then the simplest; a
    pair's spelling with the columns in order first."""
    if not found:
        return found
    best: dict[int, float] = {}
    for c, _, _ in found:
        best[c.n_fitted] = min(best.get(c.n_fitted, math.inf), c.worst_residual)
    out = []
    for c, m, key in found:
        b = best[c.n_fitted]
        weaker = c.worst_residual > max(_RATIO * b, _EXACT)
        c = dataclasses.replace(c, weaker=weaker, best_residual=b)
        own = c.order != tuple(range(len(c.order)))
        out.append((c, m, (-c.n_fitted, weaker, *key[:-1], own, key[-1])))
    return sorted(out, key=lambda item: item[2])


def _cover(masks: list[np.ndarray], good: np.ndarray, n: int) -> tuple[tuple[int, Ranges], ...]:
    """Greedy: the candidate that fits most of the rows left, until none fits any (up to 4 parts)."""
    if not masks:
        return ()
    stack = np.stack(masks)
    left = good.copy()
    parts = []
    for _ in range(_COVER_PARTS):
        gain = np.bitwise_count(stack & left).sum(axis=1)
        best = int(np.argmax(gain))  # the first of equals: the ranking's order
        if gain[best] == 0:
            break
        taken = stack[best] & left
        parts.append((best, _ranges(np.unpackbits(taken, count=n).astype(bool))))
        left &= ~stack[best]
    return tuple(parts)


def _notes(candidates: Sequence[Candidate], a: np.ndarray, good: np.ndarray, per_row: np.ndarray,
           tol: float) -> list[str]:
    """Why several conventions fit, and which fit only within the tolerance."""
    notes = []
    top = [c for c in candidates if c.n_fitted == candidates[0].n_fitted] if candidates else []
    strong = [c for c in top if c.intrinsic and not c.weaker]  # one of each twin pair
    weak = [c for c in top if c.intrinsic and c.weaker]
    if strong and weak:
        residuals = [c.worst_residual for c in weak]
        text = (f"{len(weak)} more convention{'s fit' if len(weak) > 1 else ' fits'} these rows only within the "
                f"tolerance: worst residuals {min(residuals):.2g} to {max(residuals):.2g} rad, against "
                f"{strong[0].best_residual:.2g} for the best")
        units = {c.unit for c in strong}
        other = sorted({c.unit for c in weak} - units)
        if len(units) == 1 and other:
            biggest = float(np.max(np.abs(a[good]))) if good.any() else 0.0
            text += (f"; the angles are small (largest |angle| {biggest:.2g}), so reading them in {' or '.join(other)} "
                     f"changes the rotations by less than the tolerance; the residual says {units.pop()}")
        else:
            text += "; the residual decides against them"
        notes.append(text)
    if good.any() and per_row[good].min() >= 2:
        hints = []
        cols = a[good]
        for j in range(cols.shape[1]):
            if np.all(cols[:, j] == 0):
                hints.append(f"column a{j + 1} is 0 on every row, so its axis and place cannot be told")
        for i in range(cols.shape[1]):
            for j in range(i + 1, cols.shape[1]):
                if np.array_equal(cols[:, i], cols[:, j]):
                    hints.append(f"columns a{i + 1} and a{j + 1} are equal on every row, so their order cannot be told")
        lock = _lock_rows(top, a, good)
        if lock:
            hints.append(lock)
        if strong:
            size = float(np.max(np.abs(cols))) * strong[0].scale
            if size * size <= tol:
                hints.append(f"every rotation is small (largest angle {size:.2g} rad) and rotations of size x commute "
                             "to within x^2, so the sequence and the order of the columns hardly matter")
        if hints:
            notes.append("why no row tells the conventions that fit every row apart: " + "; ".join(hints))
    return notes


def _lock_rows(top: Sequence[Candidate], a: np.ndarray, good: np.ndarray) -> str:
    """``rows ... are at the gimbal lock of intrinsic ZYX`` for the best three-axis candidate, or ''."""
    best = next((c for c in top if not c.weaker and len(c.order) == 3), None)
    if best is None:
        return ""
    conv = convention(best.seq)
    middle = a[:, best.order[1]] * best.scale
    if conv.is_tait_bryan:
        dist = np.abs(np.cos(middle))
    else:
        dist = np.abs(np.sin(middle))
    at = good & (dist <= 1e-6)
    if not at.any():
        return ""
    return (f"{_rows_text(_ranges(at))} are at the gimbal lock of {best.label} (middle angle "
            f"{'+-90' if conv.is_tait_bryan else '0 or 180'} deg)")
