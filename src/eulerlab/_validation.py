"""Row-wise checks that a batch of 3 x 3 matrices holds rotations (generic over numpy / jax)."""

from __future__ import annotations

from typing import Any

Array = Any

#: Status codes per row, as returned by :func:`matrix_status`.
OK, NONFINITE, REFLECTION, NOT_ORTHOGONAL = 0, 1, 2, 3
REASONS = {
    NONFINITE: "holds NaN or inf",
    REFLECTION: "is a reflection (det < 0), not a rotation",
    NOT_ORTHOGONAL: "is far from orthogonal",
}


def matrix_status(xp: Any, m: Array, tol: float) -> tuple[Array, Array, Array]:
    """(status, det, deviation) per row of (..., 3, 3) ``m``.

    ``deviation`` is max |R R^T - I| over the entries; a row is NOT_ORTHOGONAL when it exceeds
    ``tol`` and a REFLECTION when det < 0 (checked first: a reflection is never "slightly off").
    """
    r = [[m[..., i, j] for j in range(3)] for i in range(3)]

    def dot(i: int, k: int) -> Array:
        return r[i][0] * r[k][0] + r[i][1] * r[k][1] + r[i][2] * r[k][2]

    dev = xp.abs(dot(0, 0) - 1)
    for i, k in ((1, 1), (2, 2)):
        dev = xp.maximum(dev, xp.abs(dot(i, k) - 1))
    for i, k in ((0, 1), (0, 2), (1, 2)):
        dev = xp.maximum(dev, xp.abs(dot(i, k)))
    det = (
        r[0][0] * (r[1][1] * r[2][2] - r[1][2] * r[2][1])
        - r[0][1] * (r[1][0] * r[2][2] - r[1][2] * r[2][0])
        + r[0][2] * (r[1][0] * r[2][1] - r[1][1] * r[2][0])
    )
    finite = xp.isfinite(dev) & xp.isfinite(det)
    status = xp.where(
        ~finite, NONFINITE, xp.where(det < 0, REFLECTION, xp.where(dev > tol, NOT_ORTHOGONAL, OK))
    )
    return status, det, dev


def surely_ok(xp: Any, m: Array, tol: float) -> Array:
    """A cheap screen: True where row (..., 3, 3) ``m`` is certainly a rotation within ``tol``.

    Checks that rows 0 and 1 are orthonormal and row 2 is their cross product, each within
    ``tol / 8``; that bounds max |R R^T - I| by about ``6 * tol / 8 < tol`` and implies det > 0.
    Rows that fail (including NaN rows) need the exact :func:`matrix_status`.
    """
    r = [[m[..., i, j] for j in range(3)] for i in range(3)]
    (a0, a1, a2), (b0, b1, b2), (c0, c1, c2) = r
    worst = xp.abs(a0 * a0 + a1 * a1 + a2 * a2 - 1)
    worst = xp.maximum(worst, xp.abs(b0 * b0 + b1 * b1 + b2 * b2 - 1))
    worst = xp.maximum(worst, xp.abs(a0 * b0 + a1 * b1 + a2 * b2))
    worst = xp.maximum(worst, xp.abs(c0 - (a1 * b2 - a2 * b1)))
    worst = xp.maximum(worst, xp.abs(c1 - (a2 * b0 - a0 * b2)))
    worst = xp.maximum(worst, xp.abs(c2 - (a0 * b1 - a1 * b0)))
    return worst <= tol / 8
