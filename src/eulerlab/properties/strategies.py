"""Singularity-aware Hypothesis strategies for Euler angles and rotation matrices.

Plain ``floats(-pi, pi)`` almost never lands on or near a gimbal lock, where most real bugs live.
These strategies put exact locks, the band 1e-17 .. 1e-2 around them and the boundary angles
(0, +-pi/2, +-pi) first, so Hypothesis both finds and *shrinks toward* them::

    from hypothesis import given
    from eulerlab.properties import strategies as els

    @given(els.near_lock_matrices("ZYX"))
    def test_my_decompose(m):
        ...

``seq`` may be a sequence string, a :class:`~eulerlab.conventions.Convention`, or a strategy of
sequence strings. Angles are radians unless ``degrees=True``; matrices are float64 (3, 3) arrays.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from hypothesis import strategies as st
from hypothesis.errors import InvalidArgument

from ..conventions import Convention, convention
from ._cases import ANGLE_CASES, MATRIX_CASES, Case

__all__ = [
    "angles",
    "bad_matrices",
    "boundary_angles",
    "exact_lock_matrices",
    "lock_angles",
    "near_lock_angles",
    "near_lock_matrices",
    "non_orthogonal_matrices",
    "rotations",
]

SeqArg = str | Convention | st.SearchStrategy[str]


def _conventions(seq: SeqArg, three_axis: bool = False) -> st.SearchStrategy[Convention]:
    if isinstance(seq, st.SearchStrategy):
        return seq.map(lambda s: _check(s, three_axis))
    return st.just(_check(seq, three_axis))


def _check(seq: Any, three_axis: bool) -> Convention:
    try:
        conv = convention(seq)
    except ValueError as exc:
        raise InvalidArgument(f"seq={seq!r} is not an Euler sequence: {exc}") from None
    if three_axis and not conv.has_lock:
        raise InvalidArgument(f"seq={seq!r} has {conv.n_axes} axes and no gimbal lock; expected a three-axis sequence")
    return conv


def _from_case(case: Case, seq: SeqArg, degrees: bool = False) -> st.SearchStrategy[np.ndarray]:
    def one(conv: Convention) -> st.SearchStrategy[np.ndarray]:
        def build(p: tuple[float, ...]) -> np.ndarray:
            out: np.ndarray = case.build(conv, p)[0]
            return np.degrees(out) if degrees and case.output == "angles" else out

        return case.strategy(conv).map(build)

    return _conventions(seq, three_axis=case.axes == (3,)).flatmap(one)


def rotations() -> st.SearchStrategy[np.ndarray]:
    """Rotation matrices, Haar-distributed for random draws (normalised Gaussian quaternions);
    shrinks toward the identity and the half-turns about the axes.

    Returns:
        A strategy of (3, 3) float64 rotation matrices.

    Examples:
        >>> from hypothesis import find, settings
        >>> from eulerlab.properties import strategies
        >>> once = settings(database=None, derandomize=True, max_examples=20)
        >>> find(strategies.rotations(), lambda m: True, settings=once).tolist()   # shrinks to the identity
        [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    """
    return _from_case(MATRIX_CASES["haar"], "ZYX")


def lock_angles(seq: SeqArg, *, degrees: bool = False) -> st.SearchStrategy[np.ndarray]:
    """Triples exactly at a lock (the middle angle is a lock value; outer angles shrink to 0).

    Args:
        seq: the convention (a sequence string, a preset or a :class:`~eulerlab.Convention`).
        degrees: draw degrees instead of radians.

    Returns:
        A strategy of (3,) float64 triples at a lock.

    Examples:
        >>> from hypothesis import find, settings
        >>> from eulerlab.properties import strategies
        >>> once = settings(database=None, derandomize=True, max_examples=20)
        >>> find(strategies.lock_angles("ZXZ"), lambda a: True, settings=once).tolist()   # proper Euler: 0 or pi
        [0.0, 3.141592653589793, 0.0]
    """
    return _from_case(ANGLE_CASES["lock"], seq, degrees)


def near_lock_angles(seq: SeqArg, *, degrees: bool = False) -> st.SearchStrategy[np.ndarray]:
    """Triples whose middle angle is 1e-17 .. 1e-2 from a lock (either side for Tait–Bryan);
    the distance shrinks toward 0 (the lock itself) and toward round powers of ten.

    Args:
        seq: the convention (a sequence string, a preset or a :class:`~eulerlab.Convention`).
        degrees: draw degrees instead of radians.

    Returns:
        A strategy of (3,) float64 triples near a lock.

    Examples:
        >>> from hypothesis import find, settings
        >>> from eulerlab.properties import strategies
        >>> once = settings(database=None, derandomize=True, max_examples=20)
        >>> from eulerlab import ambiguity
        >>> off = lambda a: ambiguity.lock_distance(a, "ZYX") > 1e-6
        >>> a = find(strategies.near_lock_angles("ZYX"), off, settings=once)
        >>> 1e-6 < float(ambiguity.lock_distance(a, "ZYX")) <= 1e-2
        True
    """
    return _from_case(ANGLE_CASES["near-lock"], seq, degrees)


def boundary_angles(seq: SeqArg, *, degrees: bool = False) -> st.SearchStrategy[np.ndarray]:
    """Every angle from 0, +-pi/2, +-pi, or the float next to it.

    Args:
        seq: the convention (a sequence string, a preset or a :class:`~eulerlab.Convention`).
        degrees: draw degrees instead of radians.

    Returns:
        A strategy of (n_axes,) float64 angle arrays.

    Examples:
        >>> from hypothesis import find, settings
        >>> from eulerlab.properties import strategies
        >>> once = settings(database=None, derandomize=True, max_examples=20)
        >>> find(strategies.boundary_angles("ZYX"), lambda a: a[1] > 1, settings=once).tolist()
        [0.0, 1.5707963267948966, 0.0]
    """
    return _from_case(ANGLE_CASES["boundary"], seq, degrees)


def angles(seq: SeqArg, *, degrees: bool = False) -> st.SearchStrategy[np.ndarray]:
    """Angle triples for ``seq``, weighted toward the singularities: exact locks first, then the
    band near them, boundary angles, and uniform angles in the box. Shrinks toward exact locks.

    Args:
        seq: the convention (a sequence string, a preset or a :class:`~eulerlab.Convention`).
        degrees: draw degrees instead of radians.

    Returns:
        A strategy of (n_axes,) float64 angle arrays.

    Examples:
        >>> from hypothesis import find, settings
        >>> from eulerlab.properties import strategies
        >>> once = settings(database=None, derandomize=True, max_examples=20)
        >>> find(strategies.angles("ZYX"), lambda a: True, settings=once).tolist()   # the simplest: the lock
        [0.0, 1.5707963267948966, 0.0]
    """
    if isinstance(seq, st.SearchStrategy):
        return _conventions(seq).flatmap(lambda conv: angles(conv, degrees=degrees))
    conv = _check(seq, False)
    parts = [boundary_angles(conv, degrees=degrees), _from_case(ANGLE_CASES["random"], conv, degrees)]
    if conv.has_lock:
        parts = [lock_angles(conv, degrees=degrees), near_lock_angles(conv, degrees=degrees), *parts]
    return st.one_of(*parts)


def exact_lock_matrices(seq: SeqArg) -> st.SearchStrategy[np.ndarray]:
    """Matrices exactly at a lock: composed in degrees, so the vanishing entries are exact zeros.

    Args:
        seq: the convention (a sequence string, a preset or a :class:`~eulerlab.Convention`).

    Returns:
        A strategy of (3, 3) float64 rotation matrices at a lock of ``seq``.

    Examples:
        >>> from hypothesis import find, settings
        >>> from eulerlab.properties import strategies
        >>> once = settings(database=None, derandomize=True, max_examples=20)
        >>> m = find(strategies.exact_lock_matrices("ZYX"), lambda m: True, settings=once)
        >>> float(m[2, 0])                                   # -sin(pitch): exactly -1 at +90 degrees
        -1.0
    """
    return _from_case(MATRIX_CASES["exact-lock"], seq)


def near_lock_matrices(seq: SeqArg, *, noise: bool = True) -> st.SearchStrategy[np.ndarray]:
    """Matrices near a lock. ``noise=True``: a tiny random rotation (1e-17 .. 1e-2 rad) times a
    locked one, so the small entries are unstructured rounding noise; ``noise=False``: composed
    from near-lock angles, so they are cos(middle) times smooth functions.

    Args:
        seq: the convention (a sequence string, a preset or a :class:`~eulerlab.Convention`).
        noise: True: a tiny random rotation times a locked one; False: composed from near-lock angles.

    Returns:
        A strategy of (3, 3) float64 rotation matrices near a lock of ``seq``.

    Examples:
        >>> from hypothesis import find, settings
        >>> from eulerlab.properties import strategies
        >>> once = settings(database=None, derandomize=True, max_examples=20)
        >>> from eulerlab import ambiguity
        >>> m = find(strategies.near_lock_matrices("ZYX"), lambda m: True, settings=once)
        >>> float(ambiguity.lock_distance_matrix(m, "ZYX")) <= 1e-2
        True
    """
    return _from_case(MATRIX_CASES["near-lock-noise" if noise else "near-lock"], seq)


def non_orthogonal_matrices(*, scale: float = 1e-12) -> st.SearchStrategy[np.ndarray]:
    """Rotations plus ``scale`` times a random perturbation (slightly non-orthogonal input).

    Args:
        scale: the size of the perturbation, a number > 0.

    Returns:
        A strategy of (3, 3) float64 matrices.

    Examples:
        >>> from hypothesis import find, settings
        >>> from eulerlab.properties import strategies
        >>> once = settings(database=None, derandomize=True, max_examples=20)
        >>> import numpy as np
        >>> m = find(strategies.non_orthogonal_matrices(), lambda m: True, settings=once)
        >>> 0 < float(np.abs(m @ m.T - np.eye(3)).max()) < 1e-11
        True
    """
    if not (isinstance(scale, int | float) and math.isfinite(scale) and scale >= 0):
        raise InvalidArgument(f"scale={scale!r} must be a finite number >= 0")
    base = MATRIX_CASES["non-orthogonal"]

    def build(p: tuple[float, ...]) -> np.ndarray:
        m: np.ndarray = base.build(convention("ZYX"), p)[0]
        rot: np.ndarray = MATRIX_CASES["haar"].build(convention("ZYX"), p[:4])[0]
        out: np.ndarray = rot + (m - rot) * (scale / 1e-12)
        return out

    return base.strategy(convention("ZYX")).map(build)


def bad_matrices() -> st.SearchStrategy[np.ndarray]:
    """Inputs that are not rotations: reflections, scaled and sheared matrices, NaN and inf.

    Returns:
        A strategy of (3, 3) float64 matrices that are not rotations.

    Examples:
        >>> from hypothesis import find, settings
        >>> from eulerlab.properties import strategies
        >>> once = settings(database=None, derandomize=True, max_examples=20)
        >>> import numpy as np
        >>> float(np.linalg.det(find(strategies.bad_matrices(), lambda m: True, settings=once)))   # a reflection
        -1.0
    """
    def corrupt(args: tuple[np.ndarray, int, float]) -> np.ndarray:
        m, kind, value = args
        if kind == 0:
            return -m
        if kind == 1:
            return m @ np.diag([1.0, 1.0, -1.0])
        if kind == 2:
            return m * (1.5 + abs(value))
        if kind == 3:
            sheared: np.ndarray = m + np.array([[0.0, 0.3 + abs(value), 0.0], [0.0] * 3, [0.0] * 3])
            return sheared
        out = m.copy()
        out[int(abs(value) * 8) % 3, 1] = np.nan if kind == 4 else np.inf
        return out

    return st.tuples(rotations(), st.integers(0, 5), st.floats(0, 1)).map(corrupt)
