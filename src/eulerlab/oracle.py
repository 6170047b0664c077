"""An mpmath reference for compose/decompose, and error measures in ulps.

The oracle is written independently of :mod:`eulerlab._kernels`: compose multiplies the
elementary rotation matrices in ``dps`` decimal digits; decompose first orthonormalises the
(binary-exact) input in high precision (polar iteration), then applies the textbook formulas per
kind, which are exact in high precision unless the rotation is within ~10^-dps of the lock.
"""

from __future__ import annotations

from collections.abc import Sequence

import mpmath
import numpy as np

from ._typing import ArrayLike
from .conventions import Convention, convention

__all__ = [
    "DEFAULT_DPS",
    "compose_exact",
    "decompose_exact",
    "matrix_error_ulps",
    "ulp_error",
]

#: Working precision (decimal digits) of the oracle.
DEFAULT_DPS = 60

#: a 3 x 3 matrix of mpmath numbers (row lists)
MpMatrix = list[list[mpmath.mpf]]


def _elementary(axis: int, angle: mpmath.mpf) -> MpMatrix:
    c, s = mpmath.cos(angle), mpmath.sin(angle)
    m = [[mpmath.mpf(int(i == j)) for j in range(3)] for i in range(3)]
    p, q = (axis + 1) % 3, (axis + 2) % 3
    m[p][p], m[p][q], m[q][p], m[q][q] = c, -s, s, c
    return m


def _matmul(a: MpMatrix, b: MpMatrix) -> MpMatrix:
    return [[mpmath.fsum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def compose_exact(
    angles: Sequence[float], seq: str | Convention, *, degrees: bool = False, dps: int = DEFAULT_DPS
) -> MpMatrix:
    """The rotation matrix of one triple (binary floats taken exactly), as 3 x 3 mpf lists.

    Args:
        angles: one triple in argument order (radians unless ``degrees``).
        seq: the convention.
        degrees: the angles are in degrees.
        dps: the decimal digits mpmath works with.

    Returns:
        3 x 3 lists of mpmath numbers.

    Examples:
        >>> import mpmath
        >>> from eulerlab import oracle
        >>> m = oracle.compose_exact([0.1, 0.2, 0.3], "ZYX")   # 3 x 3 mpmath numbers, 60 digits
        >>> mpmath.nstr(m[2][0], 20)
        '-0.19866933079506122634'
    """
    conv = convention(seq)
    if len(angles) != conv.n_axes:
        raise ValueError(f"expected {conv.n_axes} angles for {conv.seq!r}, got {len(angles)}: {angles!r}")
    with mpmath.workdps(dps):
        a = [mpmath.mpf(float(v)) for v in angles]
        if degrees:
            a = [v * mpmath.pi / 180 for v in a]
        mats = [_elementary(ax, v) for ax, v in zip(conv.axes, a)]
        if not conv.intrinsic:
            mats = mats[::-1]
        out = mats[0]
        for m in mats[1:]:
            out = _matmul(out, m)
        return out


def _orthonormalise(m: MpMatrix, dps: int) -> MpMatrix:
    """Polar factor by Newton's iteration X <- (X + X^-T) / 2 (quadratic convergence)."""
    x = mpmath.matrix(m)
    tol = mpmath.mpf(10) ** (-dps + 5)
    for _ in range(100):
        nxt = (x + (x**-1).T) / 2
        if mpmath.mnorm(nxt - x, 1) < tol:
            x = nxt
            break
        x = nxt
    return [[x[i, j] for j in range(3)] for i in range(3)]


def decompose_exact(
    matrix: ArrayLike, seq: str | Convention, *, dps: int = DEFAULT_DPS
) -> list[mpmath.mpf]:
    """Angles (mpf, radians, argument order) of one (3, 3) matrix, orthonormalised exactly first.

    At an exact lock (cos-scaled entries all zero after orthonormalisation to ``dps`` digits) the
    third angle of the argument order is set to 0, as eulerlab's default split policy.

    Args:
        matrix: one (3, 3) matrix (its binary floats taken exactly).
        seq: the convention.
        dps: the decimal digits mpmath works with.

    Returns:
        The angles as mpmath numbers, radians, in argument order.

    Examples:
        >>> import eulerlab
        >>> from eulerlab import oracle
        >>> [round(float(a), 15) for a in oracle.decompose_exact(eulerlab.compose([0.1, 0.2, 0.3], "ZYX"), "ZYX")]
        [0.1, 0.2, 0.3]
    """
    conv = convention(seq)
    if conv.n_axes != 3:
        raise ValueError(f"decompose_exact needs a three-axis sequence, got {conv.seq!r}")
    m = np.asarray(matrix, dtype=float)
    if m.shape != (3, 3):
        raise ValueError(f"decompose_exact takes one (3, 3) matrix, got shape {m.shape}")
    with mpmath.workdps(dps):
        r = _orthonormalise([[mpmath.mpf(float(v)) for v in row] for row in m], dps)
        if not conv.intrinsic:  # extrinsic "abc"(a1,a2,a3) = intrinsic "CBA"(a3,a2,a1)
            return decompose_exact_mp(r, conv.counterpart, dps)[::-1]
        return decompose_exact_mp(r, conv, dps)


def decompose_exact_mp(r: MpMatrix, conv: Convention, dps: int = DEFAULT_DPS) -> list[mpmath.mpf]:
    """Textbook formulas on an (orthonormal, mpf) intrinsic-sequence matrix."""
    i, j, last = conv.axes
    tiny = mpmath.mpf(10) ** (-dps + 10)
    if conv.is_tait_bryan:
        k = last
        sign = 1 if (j - i) % 3 == 1 else -1
        # R = R_i(a1) R_j(a2) R_k(a3): R[i][k] = sign * sin(a2)
        s2 = sign * r[i][k]
        c2 = mpmath.sqrt(r[i][i] ** 2 + r[i][j] ** 2)
        a2 = mpmath.atan2(s2, c2)
        if c2 > tiny:
            a1 = mpmath.atan2(-sign * r[j][k], r[k][k])
            a3 = mpmath.atan2(-sign * r[i][j], r[i][i])
        else:  # lock: a3 = 0, then R = R_i(a1) R_j(a2): column j is R_i(a1) e_j
            a3 = mpmath.mpf(0)
            a1 = mpmath.atan2(sign * r[k][j], r[j][j])
        return [a1, a2, a3]
    k = 3 - i - j
    sign = 1 if (j - i) % 3 == 1 else -1
    # R = R_i(a1) R_j(a2) R_i(a3): R[i][i] = cos(a2)
    s2 = mpmath.sqrt(r[i][j] ** 2 + r[i][k] ** 2)
    a2 = mpmath.atan2(s2, r[i][i])
    if s2 > tiny:
        a1 = mpmath.atan2(r[j][i], -sign * r[k][i])
        a3 = mpmath.atan2(r[i][j], sign * r[i][k])
    else:
        a3 = mpmath.mpf(0)
        a1 = mpmath.atan2(sign * r[k][j], r[j][j])
    return [a1, a2, a3]


def ulp_error(computed: float, exact: mpmath.mpf | float) -> float:
    """|computed - exact| in units in the last place of ``exact`` (float64 spacing at |exact|).

    Args:
        computed: a float.
        exact: the exact value (an mpmath number or a float).

    Returns:
        The error in ulps of ``exact``.

    Examples:
        >>> import numpy as np
        >>> from eulerlab import oracle
        >>> float(oracle.ulp_error(np.nextafter(1.0, 2.0), 1.0))
        1.0
    """
    c = float(computed)
    e = mpmath.mpf(exact)
    spacing = float(np.spacing(abs(float(e))))
    if spacing == 0 or not np.isfinite(c):
        return float("inf") if c != float(e) else 0.0
    return float(abs(mpmath.mpf(c) - e) / spacing)


def matrix_error_ulps(computed: ArrayLike, exact: MpMatrix) -> float:
    """max |computed - exact| over the entries, in ulps of 1 (float64 eps = 2^-52).

    Entries of a rotation are at most 1 in magnitude, so this is the absolute error that the
    accuracy targets speak of (1.5e-15 = 6.8 ulps of 1), without the blow-up that relative ulps
    show for entries that are exactly zero.

    Args:
        computed: a (3, 3) float matrix.
        exact: the exact matrix (:func:`compose_exact`).

    Returns:
        The largest entry error, in units of 2^-52.

    Examples:
        >>> import eulerlab
        >>> from eulerlab import oracle
        >>> a = [0.1, 0.2, 0.3]
        >>> oracle.matrix_error_ulps(eulerlab.compose(a, "ZYX"), oracle.compose_exact(a, "ZYX")) < 2   # ulps of 1
        True
    """
    c = np.asarray(computed, dtype=float)
    worst = mpmath.mpf(0)
    for i in range(3):
        for j in range(3):
            worst = max(worst, abs(mpmath.mpf(float(c[i, j])) - exact[i][j]))
    return float(worst / mpmath.mpf(np.finfo(float).eps))
