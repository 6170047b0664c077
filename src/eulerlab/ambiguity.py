"""Non-uniqueness of Euler angles: equivalent triples, the lock family, canonical form, continuity.

Every rotation away from the lock has exactly two triples with all three angles in (-pi, pi]:

* Tait–Bryan: ``(a1, a2, a3)`` and ``(a1 + pi, pi - a2, a3 + pi)``
* proper Euler: ``(a1, a2, a3)`` and ``(a1 + pi, -a2, a3 + pi)``

and exactly one of them lies in the canonical box (middle angle in [-pi/2, pi/2], resp. [0, pi]).
At the lock the class is a one-parameter family: only ``a1 + kappa * a3`` is determined, with
``kappa = +1`` (the sum) or ``-1`` (the difference) depending on the lock's side and the sequence
(:func:`identifiable_sign`). All functions take any leading batch shape and radians unless
``degrees``; they work on numpy input (and return numpy).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import _args
from ._typing import ArrayLike, NumericArray
from ._validation import ORTHOGONALITY_TOL, invalid_rows
from .conventions import Convention, convention

__all__ = [
    "LockFamily",
    "alternate",
    "canonicalize",
    "equivalent",
    "identifiable_sign",
    "lock_distance",
    "lock_distance_matrix",
    "lock_family",
    "nearest",
    "unwrap",
    "wrap",
]

TWO_PI = 2 * math.pi


@_args.nan_in_nan_out
def wrap(x: ArrayLike) -> np.ndarray:
    """Angles (radians) wrapped into (-pi, pi]; values already inside are returned unchanged
    (bit for bit), so wrapping costs no accuracy where it is not needed. NaN stays NaN, inf
    becomes NaN.

    Args:
        x: angles of any shape, radians.

    Returns:
        The angles in (-pi, pi], float64, the shape of ``x``.

    Raises:
        ValueError: a non-real dtype.

    Examples:
        >>> import numpy as np
        >>> from eulerlab import ambiguity
        >>> ambiguity.wrap([3 * np.pi / 2, -np.pi, np.pi]).round(6).tolist()   # (-pi, pi]
        [-1.570796, 3.141593, 3.141593]
    """
    x = _args.real_array("x", x)
    with np.errstate(invalid="ignore"):  # inf: NaN
        y = np.remainder(x + math.pi, TWO_PI) - math.pi  # [-pi, pi)
    y = np.where(y == -math.pi, math.pi, y)
    return np.where((x > -math.pi) & (x <= math.pi), x, y)


def _three_axis(seq: str | Convention, what: str) -> Convention:
    conv = convention(seq)
    if conv.n_axes != 3:
        raise ValueError(
            f"{what} needs a three-axis sequence, got {conv.seq!r} ({conv.n_axes} axes): "
            "sequences with fewer axes have a unique decomposition and no lock"
        )
    return conv


def _angles(angles: NumericArray, conv: Convention, degrees: bool, name: str = "angles") -> np.ndarray:
    _args.flag("degrees", degrees)
    a = _args.real_array(name, angles, (conv.n_axes,))
    return np.deg2rad(a) if degrees else a


def _out(a: np.ndarray, degrees: bool) -> np.ndarray:
    return np.rad2deg(a) if degrees else a


@_args.nan_in_nan_out
def alternate(angles: ArrayLike, seq: str | Convention, *, degrees: bool = False) -> np.ndarray:
    """The other triple of each rotation's class (the class move above), wrapped into (-pi, pi].

    Args:
        angles: (..., 3) triples in argument order (radians unless ``degrees``).
        seq: a three-axis convention.
        degrees: the angles (and the result) are in degrees.

    Returns:
        (..., 3) the other member of each class.

    Raises:
        ValueError: a convention with fewer than three axes, a wrong shape or dtype.

    Examples:
        >>> from eulerlab import ambiguity
        >>> ambiguity.alternate([0.4, 1.2, -0.7], "ZYX").round(6).tolist()   # the same rotation
        [-2.741593, 1.941593, 2.441593]
    """
    conv = _three_axis(seq, "alternate")
    a = _angles(angles, conv, degrees)
    mid = math.pi - a[..., 1] if conv.is_tait_bryan else -a[..., 1]
    out = np.stack([wrap(a[..., 0] + math.pi), wrap(mid), wrap(a[..., 2] + math.pi)], axis=-1)
    return _out(out, degrees)


@_args.nan_in_nan_out
def canonicalize(angles: ArrayLike, seq: str | Convention, *, degrees: bool = False) -> np.ndarray:
    """The equivalent triple in the canonical box: outer angles in (-pi, pi], middle in
    [-pi/2, pi/2] (Tait–Bryan) or [0, pi] (proper Euler). Sequences with fewer axes: wrapped.

    Args:
        angles: (..., n_axes) angles in argument order (radians unless ``degrees``).
        seq: the convention.
        degrees: the angles (and the result) are in degrees.

    Returns:
        (..., n_axes) the canonical member of each class.

    Raises:
        ValueError: a wrong shape or dtype, an unknown ``seq``.

    Examples:
        >>> from eulerlab import ambiguity
        >>> ambiguity.canonicalize([-2.741593, 1.941593, 2.441593], "ZYX").round(6).tolist()   # middle back in the box
        [0.4, 1.2, -0.7]
    """
    conv = convention(seq)
    a = wrap(_angles(angles, conv, degrees))
    if conv.n_axes == 3:
        mid = a[..., 1]
        outside = np.abs(mid) > math.pi / 2 if conv.is_tait_bryan else mid < 0
        a = np.where(outside[..., None], alternate(a, conv), a)
    return _out(a, degrees)


@_args.nan_in_nan_out
def equivalent(angles: ArrayLike, seq: str | Convention, *, degrees: bool = False) -> np.ndarray:
    """(..., 2, 3): the canonical triple of each rotation, then the other one of its class.

    Args:
        angles: (..., 3) triples in argument order (radians unless ``degrees``).
        seq: a three-axis convention.
        degrees: the angles (and the result) are in degrees.

    Returns:
        (..., 2, 3) the two members of each class, the canonical one first.

    Raises:
        ValueError: a convention with fewer than three axes, a wrong shape or dtype.

    Examples:
        >>> from eulerlab import ambiguity
        >>> [t.round(6).tolist() for t in ambiguity.equivalent([0.4, 1.2, -0.7], "ZYX")]
        [[0.4, 1.2, -0.7], [-2.741593, 1.941593, 2.441593]]
    """
    _three_axis(seq, "equivalent")  # named as the function the user called
    can = canonicalize(angles, seq, degrees=degrees)
    return np.stack([can, alternate(can, seq, degrees=degrees)], axis=-2)


@_args.nan_in_nan_out
def identifiable_sign(middle: ArrayLike, seq: str | Convention, *, degrees: bool = False) -> np.ndarray:
    """kappa (+1 or -1) such that ``a1 + kappa * a3`` is what the data fix near the lock the
    middle angle is on (the other combination becomes free at the lock).

    Tait–Bryan: ``kappa = parity * sign(sin a2)``, parity +1 for cyclic intrinsic axes (XYZ, YZX,
    ZXY); proper Euler: ``kappa = sign(cos a2)`` (sum at a2 = 0, difference at a2 = pi).

    Args:
        middle: middle angles of any shape (radians unless ``degrees``).
        seq: a three-axis convention.
        degrees: the middle angles are in degrees.

    Returns:
        +1.0 or -1.0 per middle angle.

    Raises:
        ValueError: a convention with fewer than three axes, a wrong shape or dtype.

    Examples:
        >>> import numpy as np
        >>> from eulerlab import ambiguity
        >>> ambiguity.identifiable_sign(np.pi / 2 - 0.01, "ZYX").tolist()   # near +90 deg: a1 - a3 is fixed
        -1.0
    """
    conv = _three_axis(seq, "identifiable_sign")
    degrees = _args.flag("degrees", degrees)
    m = _args.real_array("middle", middle)
    m = np.deg2rad(m) if degrees else m
    if conv.is_tait_bryan:
        return conv.parity * np.where(np.sin(m) >= 0, 1.0, -1.0)
    return np.where(np.cos(m) >= 0, 1.0, -1.0)


@_args.nan_in_nan_out
def lock_distance(angles: ArrayLike, seq: str | Convention, *, degrees: bool = False) -> np.ndarray:
    """Distance (radians, or degrees) from the rotation to the nearest locked rotation.

    This is the geodesic distance on SO(3) to the locked set, which equals the middle angle's
    distance to its lock value: ``pi/2 - |a2|`` (Tait–Bryan), ``min(a2, pi - a2)`` (proper),
    for angles in the canonical box.

    Args:
        angles: (..., 3) triples in argument order (radians unless ``degrees``).
        seq: a three-axis convention.
        degrees: the angles (and the result) are in degrees.

    Returns:
        (...) distances >= 0 (radians, or degrees).

    Raises:
        ValueError: a convention with fewer than three axes, a wrong shape or dtype.

    Examples:
        >>> import numpy as np
        >>> from eulerlab import ambiguity
        >>> float(ambiguity.lock_distance([0.0, np.pi / 2 - 0.01, 0.0], "ZYX")).__round__(12)   # radians to the lock
        0.01
    """
    conv = _three_axis(seq, "lock_distance")
    mid = canonicalize(angles, conv, degrees=degrees)[..., 1]
    mid = np.deg2rad(mid) if degrees else mid
    d = math.pi / 2 - np.abs(mid) if conv.is_tait_bryan else np.minimum(mid, math.pi - mid)
    return _out(d, degrees)


@_args.nan_in_nan_out
def lock_distance_matrix(
    matrix: ArrayLike, seq: str | Convention, *, degrees: bool = False, tol: float = ORTHOGONALITY_TOL,
    invalid: str = "raise",
) -> np.ndarray:
    """:func:`lock_distance` read directly (and stably) from (..., 3, 3) rotation matrices:
    ``atan2(|cos-scaled entries|, |locking entry|)``, accurate down to 1e-300 from the lock.

    Rows that are not rotations (reflections, or further than ``tol`` in max |R R^T - I| from
    orthogonal) raise a ValueError naming the row, or give NaN with ``invalid="nan"``; NaN or inf
    entries give NaN.

    Args:
        matrix: (..., 3, 3) rotation matrices.
        seq: a three-axis convention.
        degrees: return degrees.
        tol: the largest max |R R^T - I| accepted as a rotation.
        invalid: ``"raise"`` (default) or ``"nan"`` for rows that are not rotations.

    Returns:
        (...) distances >= 0 (radians, or degrees).

    Raises:
        ValueError: a row that is not a rotation (with ``invalid="raise"``), a convention with fewer
            than three axes, a wrong shape or dtype.

    Examples:
        >>> import numpy as np, eulerlab
        >>> from eulerlab import ambiguity
        >>> R = eulerlab.compose([0.3, np.pi / 2 - 1e-9, 0.1], "ZYX")
        >>> float(ambiguity.lock_distance_matrix(R, "ZYX")) < 2e-9     # read from the matrix, stably
        True
    """
    conv = _three_axis(seq, "lock_distance_matrix")
    degrees = _args.flag("degrees", degrees)
    _args.choice("invalid", invalid, ("raise", "nan"))
    tol = _args.tolerance("tol", tol)
    m = _args.real_array("matrix", matrix, (3, 3))
    bad = invalid_rows(np, m, tol, invalid)
    i, j = conv.intrinsic_axes[0], conv.intrinsic_axes[1]
    k = 3 - i - j
    if conv.is_tait_bryan:  # R[i, k] = +-sin(a2); row i and column k carry cos(a2)
        lock_entry = m[..., i, k]
        h = np.hypot(np.hypot(m[..., i, i], m[..., i, j]), np.hypot(m[..., j, k], m[..., k, k]))
    else:  # R[i, i] = cos(a2); the rest of row i and column i carry sin(a2)
        lock_entry = m[..., i, i]
        h = np.hypot(np.hypot(m[..., i, j], m[..., i, k]), np.hypot(m[..., j, i], m[..., k, i]))
    d = np.where(bad, np.nan, np.arctan2(h / math.sqrt(2), np.abs(lock_entry)))
    return _out(d, degrees)


@dataclass(frozen=True)
class LockFamily:
    """The one-parameter family of triples of a locked rotation.

    Attributes:
        seq: the sequence.
        middle: the lock value of the middle angle (radians).
        kappa: +1 if ``a1 + a3`` is fixed, -1 if ``a1 - a3`` is fixed.
        value: the fixed combination ``a1 + kappa * a3``, in (-pi, pi] (radians).
    """

    seq: str
    middle: float
    kappa: int

    value: float

    @property
    def fixed(self) -> str:
        """The determined combination, e.g. ``"a1 - a3"``."""
        return "a1 + a3" if self.kappa > 0 else "a1 - a3"

    @property
    def free(self) -> str:
        """The combination the rotation does not determine."""
        return "a1 - a3" if self.kappa > 0 else "a1 + a3"

    @_args.nan_in_nan_out
    def member(self, a3: ArrayLike) -> np.ndarray:
        """(..., 3) triples of the family with the given third angle(s) (radians)."""
        a3 = _args.real_array("a3", a3)
        a1 = wrap(self.value - self.kappa * a3)
        return np.stack([a1, np.full_like(a3, self.middle), wrap(a3)], axis=-1)


@_args.nan_in_nan_out
def lock_family(angles: ArrayLike, seq: str | Convention, *, degrees: bool = False) -> LockFamily:
    """The lock family of one locked triple (3,): which combination is fixed, and its value.

    Args:
        angles: (3,) one triple exactly at a lock (radians unless ``degrees``).
        seq: a three-axis convention.
        degrees: the angles are in degrees.

    Returns:
        A :class:`LockFamily`: the fixed combination (``fixed``, ``value``) and the free one.

    Raises:
        ValueError: the triple is not at a lock (its middle angle is not a lock value), a
            convention with fewer than three axes, a wrong shape.

    Examples:
        >>> import numpy as np
        >>> from eulerlab import ambiguity
        >>> fam = ambiguity.lock_family([0.5, np.pi / 2, 0.2], "ZYX")
        >>> fam.fixed, round(float(fam.value), 12)     # only a1 - a3 survives at this lock
        ('a1 - a3', 0.3)
    """
    conv = _three_axis(seq, "lock_family")
    a = canonicalize(angles, conv, degrees=degrees)
    a = np.deg2rad(a) if degrees else a
    if a.shape != (3,):
        raise ValueError(f"lock_family takes one triple of shape (3,), got shape {a.shape}")
    locks = np.array(conv.lock_values)
    idx = int(np.argmin(np.abs(locks - a[1])))
    if abs(a[1] - locks[idx]) > 4 * np.finfo(float).eps:
        raise ValueError(
            f"{tuple(float(v) for v in a)} is not at a lock of {conv.seq!r}: the middle angle "
            f"{a[1]!r} is {abs(a[1] - locks[idx]):.3g} rad from the lock value {locks[idx]!r}"
        )
    kappa = int(identifiable_sign(locks[idx], conv))
    return LockFamily(conv.seq, float(locks[idx]), kappa, float(wrap(a[0] + kappa * a[2])))


def _torus_dist2(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    d2: np.ndarray = np.sum(wrap(a - b) ** 2, axis=-1)
    return d2


@_args.nan_in_nan_out
def nearest(
    angles: ArrayLike,
    seq: str | Convention,
    reference: ArrayLike,
    *,
    degrees: bool = False,
    lock_tol: float = 0.0,
) -> np.ndarray:
    """The member of each rotation's class nearest (Euclidean, mod 2 pi) to ``reference``,
    unwrapped to lie within pi of it per angle (so it may leave (-pi, pi]).

    Rotations within ``lock_tol`` (radians, or degrees) of the lock -- exactly at it by default
    -- are treated as locked: the fixed combination is kept and the free one is taken from the
    reference. A tolerance > 0 trades up to about ``lock_tol`` of reconstruction accuracy for
    continuity.

    Args:
        angles: (..., 3) triples to replace in argument order (radians unless ``degrees``).
        seq: a three-axis convention.
        degrees: the angles (and the result) are in degrees.
        reference: (..., 3) the triples to stay near (broadcast against ``angles``).
        lock_tol: a real number >= 0 (inf: every rotation is treated as locked).

    Returns:
        (..., 3) the nearest member of each class, unwrapped toward ``reference``.

    Raises:
        ValueError: a bad ``lock_tol``, a convention with fewer than three axes, a wrong shape.

    Examples:
        >>> from eulerlab import ambiguity
        >>> ambiguity.nearest([0.4, 1.2, -0.7], "ZYX", reference=[-2.7, 1.9, 2.4]).round(6).tolist()
        [-2.741593, 1.941593, 2.441593]
    """
    conv = convention(seq)
    a = _angles(angles, conv, degrees)
    lock_tol = _args.tolerance("lock_tol", lock_tol, inf=True)
    ref = _angles(reference, conv, degrees, "reference")
    try:
        ref = np.broadcast_to(ref, a.shape)
    except ValueError:
        raise ValueError(f"reference must broadcast to the angles' shape {a.shape}, got shape {ref.shape}") from None
    if conv.n_axes < 3:
        return _out(ref + wrap(a - ref), degrees)
    can = canonicalize(a, conv)
    alt = alternate(can, conv)
    pick = np.where((_torus_dist2(alt, ref) < _torus_dist2(can, ref))[..., None], alt, can)
    out = ref + wrap(pick - ref)
    tol = math.radians(lock_tol) if degrees else lock_tol
    locked = lock_distance(can, conv) <= tol
    if np.any(locked):
        kappa = identifiable_sign(can[..., 1], conv)
        value = can[..., 0] + kappa * can[..., 2]
        delta = wrap(value - (ref[..., 0] + kappa * ref[..., 2]))
        if conv.is_tait_bryan:
            lock_mid = np.copysign(math.pi / 2, can[..., 1])
        else:
            lock_mid = np.where(can[..., 1] > math.pi / 2, math.pi, 0.0)
        proj = np.stack(
            [ref[..., 0] + delta / 2, ref[..., 1] + wrap(lock_mid - ref[..., 1]), ref[..., 2] + kappa * delta / 2],
            axis=-1,
        )
        out = np.where(locked[..., None], proj, out)
    return _out(out, degrees)


@_args.nan_in_nan_out
def unwrap(
    angles: ArrayLike,
    seq: str | Convention,
    *,
    degrees: bool = False,
    lock_tol: float = 0.0,
    start: ArrayLike | None = None,
    locked: ArrayLike | None = None,
) -> np.ndarray:
    """A continuous version of a trajectory of triples (N, n): each sample replaced by the member
    of its class nearest to the previous output sample; the first sample is kept as given, unless
    the trajectory continues one whose last output sample is ``start``.

    A sample with a NaN or inf angle is returned as given and skipped: the next one continues from
    the last finite output sample. Samples treated as locked (within ``lock_tol`` of the lock,
    exactly at it by default, and those ``locked`` names) keep their fixed combination and take the
    free one from the previous output sample, as :func:`nearest` does.

    Vectorised, also through locked samples: a few numpy operations per run of samples that are
    all unlocked or all locked at one side of the lock, none per sample.

    Args:
        angles: (N, n_axes) a trajectory of triples in time order (radians unless ``degrees``).
        seq: the convention.
        degrees: the angles (and ``start``, and the result) are in degrees.
        lock_tol: a real number >= 0: samples this close to the lock are treated as locked.
        start: (n_axes,) the last output sample of the trajectory this one continues (a chunk's
            predecessor); None: the first finite sample is kept as given.
        locked: (N,) booleans: samples to treat as locked besides those within ``lock_tol`` (a fit's
            ``locked``, decided from its uncertainty); ignored by sequences with fewer axes.

    Returns:
        (N, n_axes) the continuous trajectory.

    Raises:
        ValueError: a wrong shape or dtype, a bad ``lock_tol``, ``start`` or ``locked``.

    Examples:
        >>> import numpy as np
        >>> from eulerlab import ambiguity
        >>> path = np.array([[3.1, 0.2, 0.0], [-3.1, 0.2, 0.0]])   # a jump of 2 pi - 0.08 in a1
        >>> ambiguity.unwrap(path, "ZYX").round(6).tolist()
        [[3.1, 0.2, 0.0], [3.183185, 0.2, 0.0]]
        >>> ambiguity.unwrap(path[1:], "ZYX", start=path[0]).round(6).tolist()   # the same, chunk by chunk
        [[3.183185, 0.2, 0.0]]
    """
    conv = convention(seq)
    given = _args.real_array("angles", angles, (conv.n_axes,)).copy()  # what is returned as given, bit for bit
    a = _angles(given, conv, degrees)
    lock_tol = _args.tolerance("lock_tol", lock_tol, inf=True)
    if a.ndim != 2:
        raise ValueError(f"unwrap takes a trajectory of shape (N, {conv.n_axes}), got shape {a.shape}")
    first = None if start is None else _angles(start, conv, degrees, "start")
    if first is not None and (first.shape != (conv.n_axes,) or not np.isfinite(first).all()):
        raise ValueError(f"start must be one finite sample of shape ({conv.n_axes},), got {_args.show(start)}"
                         f"{'' if first.shape != (conv.n_axes,) else f' = {first.tolist()}'}")
    flagged = np.zeros(len(a), dtype=bool) if locked is None else np.asarray(locked)
    if flagged.dtype != bool or flagged.shape != (len(a),):
        raise ValueError(f"locked must be ({len(a)},) booleans, one per sample, got {_args.show(locked)}")
    rows = np.flatnonzero(np.isfinite(a).all(axis=1))
    if first is None:
        if rows.size == 0:
            return given
        first, rows = a[rows[0]], rows[1:]
    if rows.size:
        tol = math.radians(lock_tol) if degrees else lock_tol
        given[rows] = _out(_follow(a[rows], conv, first, tol, flagged[rows]), degrees)
    return given


def _follow(a: np.ndarray, conv: Convention, start: np.ndarray, tol: float, flagged: np.ndarray) -> np.ndarray:
    """:func:`unwrap`'s pass over finite samples ``a`` (m, n_axes), radians, after the output sample
    ``start``; the samples within ``tol`` of the lock or ``flagged`` are locked.

    The samples come in runs, each run unlocked or locked at one side of the lock, and each run is one
    vectorised step from the output sample before it:

    * unlocked: each sample is the member of its class nearest the previous output. The class move
      is an isometry of the angle torus, so whether the branch flips from one sample to the next does
      not depend on the branch: the branch is a running parity of flips, then whole turns are added.
    * locked with sign kappa (what :func:`nearest` does sample by sample): the fixed combination
      ``g = a1 + kappa a3`` follows the samples' own, turned by whole turns; the free one
      ``f = a1 - kappa a3`` is carried over unchanged from the sample before the run; the middle
      angle is the lock value, turned to the previous. ``a1 = (g + f) / 2``, ``a3 = kappa (g - f) / 2``.
    """
    if conv.n_axes < 3:  # a unique decomposition: whole turns only
        return _turned(start, a)
    can = canonicalize(a, conv)
    alt = alternate(can, conv)
    kappa = identifiable_sign(can[:, 1], conv)
    side = np.where((lock_distance(can, conv) <= tol) | flagged, kappa, 0.0)  # 0: unlocked, else kappa
    if conv.is_tait_bryan:
        lock_mid = np.copysign(math.pi / 2, can[:, 1])
    else:
        lock_mid = np.where(can[:, 1] > math.pi / 2, math.pi, 0.0)
    out = np.empty_like(a)
    bounds = [0, *(np.flatnonzero(np.diff(side)) + 1).tolist(), len(a)]
    prev = start
    for s, e in zip(bounds[:-1], bounds[1:]):
        k = side[s]
        if k == 0.0:
            c, al = can[s:e], alt[s:e]
            first_alt = _torus_dist2(al[0], prev) < _torus_dist2(c[0], prev)
            flips = _torus_dist2(al[1:], c[:-1]) < _torus_dist2(c[1:], c[:-1])
            branch = (int(first_alt) + np.concatenate([[0], np.cumsum(flips)])) % 2
            out[s:e] = _turned(prev, np.where(branch[:, None] == 1, al, c))
        else:
            g = _turned(prev[0] + k * prev[2], can[s:e, 0] + k * can[s:e, 2])
            f = prev[0] - k * prev[2]
            out[s:e] = np.stack([(g + f) / 2, _turned(prev[1], lock_mid[s:e]), k * (g - f) / 2], axis=-1)
        prev = out[e - 1]
    return out


def _turned(start: np.ndarray | float, x: np.ndarray) -> np.ndarray:
    """``x`` (m, ...) turned by whole turns per sample so that each lies within pi of the one before
    (the first within pi of ``start``): x + 2 pi k, k integer, counted by a cumulative sum (one
    rounding per sample, no drift)."""
    steps = np.diff(np.concatenate([np.reshape(start, (1, *x.shape[1:])), x]), axis=0)
    return x - TWO_PI * np.cumsum(np.round(steps / TWO_PI), axis=0)
