"""Array-namespace-generic compose/decompose kernels (numpy or jax.numpy), no input checking.

Every sequence is mapped onto one canonical sequence by a permutation of the axes, which only
reorders (and for proper Euler sequences negates) matrix entries and so is exact:

* Tait–Bryan intrinsic ``(i, j, k)`` -> ``XYZ`` and proper Euler ``(i, j, i)`` -> ``XYX``, with
  ``M[p, q] = s_p s_q R[perm[p], perm[q]]``, ``perm = (i, j, k)`` and ``s = (1, 1, eps)`` where
  ``eps`` is the parity of ``(i, j, k)``. The map sends axis k to ``eps * z`` so that it is a
  rotation: angles about i and j are unchanged, and a Tait–Bryan third angle flips sign when
  ``eps = -1`` (a proper Euler sequence has no rotation about k).

Decomposition is threshold-free. The middle angle comes from ``atan2(s, hypot(...))``. Of the two
outer-angle combinations ``b1 + b3`` and ``b1 - b3``, the one that the lock on the current side
(sign of the middle angle's sine or cosine) determines is read from O(1) entries, scaled by
``1 + |s2|`` >= 1; one outer angle (the *base*) is read from its own cos-scaled entries, and the
other follows from the combination. So the round trip stays within a few ulps at every distance
from the lock, including near-lock matrices whose small entries are only rounding noise.
"""

from __future__ import annotations

from typing import Any, Literal

from ._typing import NumericArray
from .conventions import Convention

LockPolicy = Literal["third", "first", "split"]
LOCK_POLICIES: tuple[str, ...] = ("third", "first", "split")



def canonical(conv: Convention) -> tuple[tuple[int, int, int], tuple[int, int, int], int]:
    """(perm, signs, eps) mapping ``conv``'s intrinsic axes onto XYZ / XYX (see module doc).

    ``M[p, q] = signs[p] * signs[q] * R[perm[p], perm[q]]`` is a proper rotation of R's frame;
    for an odd Tait–Bryan triple it sends axis k to -z, so that b3 = -a3 (the other angles equal).
    """
    ax = conv.intrinsic_axes
    i = ax[0]
    j = (i + 1) % 3 if conv.n_axes == 1 else ax[1]
    k = 3 - i - j
    eps = conv.parity
    return (i, j, k), (1, 1, eps), eps


def _sincos(xp: Any, angles: NumericArray, degrees: bool) -> tuple[NumericArray, NumericArray]:
    """sin and cos of angles; in degrees the quadrant is reduced exactly (cos(90 deg) == 0)."""
    if not degrees:
        return xp.sin(angles), xp.cos(angles)
    q = xp.round(angles / 90.0)
    r = (angles - 90.0 * q) * (xp.pi / 180.0)  # the subtraction is exact (Sterbenz)
    sr, cr = xp.sin(r), xp.cos(r)
    quadrant = q % 4
    s = xp.where(quadrant == 0, sr, xp.where(quadrant == 1, cr, xp.where(quadrant == 2, -sr, -cr)))
    c = xp.where(quadrant == 0, cr, xp.where(quadrant == 1, -sr, xp.where(quadrant == 2, -cr, sr)))
    return s, c


def compose_entries(
    xp: Any, angles: list[NumericArray], conv: Convention, degrees: bool = False
) -> list[list[NumericArray]]:
    """``conv.n_axes`` angle arrays (argument order) -> the 3 x 3 entries of R, each that shape."""
    a = list(angles) if conv.intrinsic else list(angles)[::-1]
    perm, signs, eps = canonical(conv)
    trig = [_sincos(xp, v, degrees) for v in a]
    zero, one = xp.zeros_like(a[0]), xp.ones_like(a[0])
    trig += [(zero, one)] * (3 - len(a))  # two- and one-axis sequences: zero angles, exactly
    (s1, c1), (s2, c2), (s3, c3) = trig
    if conv.is_proper:  # XYX
        m = [
            [c2, s2 * s3, s2 * c3],
            [s1 * s2, c1 * c3 - s1 * c2 * s3, -c1 * s3 - s1 * c2 * c3],
            [-c1 * s2, s1 * c3 + c1 * c2 * s3, c1 * c2 * c3 - s1 * s3],
        ]
    else:  # XYZ with b3 = eps * a3
        if eps < 0:
            s3 = -s3
        m = [
            [c2 * c3, -c2 * s3, s2],
            [c1 * s3 + s1 * s2 * c3, c1 * c3 - s1 * s2 * s3, -s1 * c2],
            [s1 * s3 - c1 * s2 * c3, s1 * c3 + c1 * s2 * s3, c1 * c2],
        ]
    inv = [perm.index(r) for r in range(3)]
    return [
        [_signed(m[inv[r]][inv[c]], signs[inv[r]] * signs[inv[c]]) for c in range(3)]
        for r in range(3)
    ]


def _signed(entry: NumericArray, sign: int) -> NumericArray:
    return -entry if sign < 0 else entry


def family_residual(xp: Any, matrix: NumericArray, conv: Convention) -> NumericArray:
    """For one- and two-axis sequences: per row, the largest entry that vanishes on the family of
    rotations the sequence can express (0 for members, up to 1 far from it)."""
    perm, _, _ = canonical(conv)
    i, j, k = perm
    if conv.n_axes == 2:  # in canonical form M = Rx(b1) Ry(b2), whose entry M[0, 1] is 0
        return xp.abs(matrix[..., i, j])
    return xp.maximum(
        xp.maximum(xp.abs(matrix[..., i, j]), xp.abs(matrix[..., i, k])),
        xp.maximum(xp.abs(matrix[..., j, i]), xp.abs(matrix[..., k, i])),
    )


def decompose_angles(
    xp: Any, matrix: NumericArray, conv: Convention, lock: LockPolicy = "third"
) -> list[NumericArray]:
    """(..., 3, 3) matrices -> the ``conv.n_axes`` angles (radians, argument order), each (...).

    ``lock`` picks the split at the exact lock, where only one outer combination is defined:
    ``"third"`` sets the last angle of the argument order to 0, ``"first"`` the first, ``"split"``
    shares the determined combination equally between the two outer angles.
    """
    perm, signs, eps = canonical(conv)

    def e(p: int, q: int) -> NumericArray:
        return _signed(matrix[..., perm[p], perm[q]], signs[p] * signs[q])

    if conv.n_axes < 3:
        out = [xp.arctan2(e(2, 1), e(1, 1))]  # column y of Rx(b1) Ry(b2) is (0, c1, s1)
        if conv.n_axes == 2:
            out.append(xp.arctan2(e(0, 2), e(0, 0)))  # row x is (c2, 0, s2)
        return out if conv.intrinsic else out[::-1]

    m00, m01, m02 = e(0, 0), e(0, 1), e(0, 2)
    m10, m11, m12 = e(1, 0), e(1, 1), e(1, 2)
    m20, m21, m22 = e(2, 0), e(2, 1), e(2, 2)
    if conv.is_proper:  # XYX
        h = xp.sqrt(0.5 * (m01 * m01 + m02 * m02 + m10 * m10 + m20 * m20))
        b2 = xp.arctan2(h, m00)
        kappa = xp.copysign(1.0, m00)
        y, x = m21 - kappa * m12, m11 + kappa * m22
        base3, base1 = (m01, m02), (m10, -m20)  # b3 = atan2(m01, m02), b1 = atan2(m10, -m20)
    else:  # XYZ
        h = xp.sqrt(0.5 * (m00 * m00 + m01 * m01 + m12 * m12 + m22 * m22))
        b2 = xp.arctan2(m02, h)
        kappa = xp.copysign(1.0, m02)
        y, x = m21 + kappa * m10, m11 - kappa * m20
        base3, base1 = (-m01, m00), (-m12, m22)
    # (y, x) is a positive multiple of (sin C, cos C), C = b1 + kappa * b3, read from O(1) entries.
    use_third = conv.intrinsic == (lock != "first")
    by, bx = base3 if use_third else base1
    locked = (by == 0) & (bx == 0)
    if lock == "split":  # base = C / 2 (times kappa for b3): the half-angle vector of (x, y)
        r = xp.hypot(x, y)
        half_y = xp.where((x + r == 0) & (y == 0), 1.0, y)
        by = xp.where(locked, kappa * half_y if use_third else half_y, by)
        bx = xp.where(locked, x + r, bx)
    else:  # base = 0 at the exact lock
        bx = bx + locked
    # Scale the base pair to max-norm 1: products with a subnormal pair would underflow and lose C.
    scale = xp.maximum(xp.abs(bx), xp.abs(by))
    bx, by = bx / scale, by / scale
    base = xp.arctan2(by, bx)
    # The other outer angle is angle((x + i y) * conj(bx + i by')), with no trig and no wrap.
    if use_third:  # b1 = C - kappa * b3
        b3, kby = base, kappa * by
        b1 = xp.arctan2(y * bx - x * kby, x * bx + y * kby)
    else:  # b3 = kappa * (C - b1)
        b1 = base
        b3 = kappa * xp.arctan2(y * bx - x * by, x * bx + y * by)
    if not conv.is_proper and eps < 0:
        b3 = -b3
    return [b1, b2, b3] if conv.intrinsic else [b3, b2, b1]
