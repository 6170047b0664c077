"""Row-wise checks that a batch of 3 x 3 matrices holds rotations (generic over numpy / jax).

Every function that needs rotations (decompose, matrix_to_quaternion, so3.log,
so3.geodesic_distance, ambiguity.lock_distance_matrix, the fits) judges its rows here, so they
all accept and refuse the same matrices with the same message.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from . import _backend
from ._typing import NumericArray

#: Status codes per row, as returned by :func:`matrix_status`.
OK, NONFINITE, REFLECTION, NOT_ORTHOGONAL = 0, 1, 2, 3
#: Rows whose max |R R^T - I| exceeds this are rejected as "far from orthogonal". Generous on
#: purpose: matrices printed to 3-4 digits (such as the seed notes' XZ example, off by 5e-4) are
#: still decomposed; they get a warning (above ``eulerlab._rotations._warn_level``) pointing to so3.project.
ORTHOGONALITY_TOL = 1e-2

REASONS = {
    NONFINITE: "holds NaN or inf",
    REFLECTION: "is a reflection (det < 0), not a rotation",
    NOT_ORTHOGONAL: "is far from orthogonal",
}


def matrix_status(xp: Any, m: NumericArray, tol: float) -> tuple[NumericArray, NumericArray, NumericArray]:
    """(status, det, deviation) per row of (..., 3, 3) ``m``.

    ``deviation`` is max |R R^T - I| over the entries; a row is NOT_ORTHOGONAL when it exceeds
    ``tol`` and a REFLECTION when det < 0 (checked first: a reflection is never "slightly off").
    NONFINITE means an entry is NaN or inf. The checks are safe for huge finite entries (1e200
    R): the sign of det is taken from the matrix scaled by its largest entry, so it cannot
    overflow, and a deviation that overflows to inf (or NaN) is "far from orthogonal". No
    floating-point warnings: NaN, inf and overflow are what this function classifies.
    """
    with np.errstate(invalid="ignore", over="ignore"):
        return _matrix_status(xp, m, tol)


def _matrix_status(xp: Any, m: NumericArray, tol: float) -> tuple[NumericArray, NumericArray, NumericArray]:
    r = [[m[..., i, j] for j in range(3)] for i in range(3)]

    def dot(i: int, k: int) -> NumericArray:
        return r[i][0] * r[k][0] + r[i][1] * r[k][1] + r[i][2] * r[k][2]

    dev = xp.abs(dot(0, 0) - 1)
    for i, k in ((1, 1), (2, 2)):
        dev = xp.maximum(dev, xp.abs(dot(i, k) - 1))
    for i, k in ((0, 1), (0, 2), (1, 2)):
        dev = xp.maximum(dev, xp.abs(dot(i, k)))
    scale = xp.max(xp.abs(m), axis=(-2, -1))
    finite = xp.isfinite(scale)
    s = xp.where(finite & (scale > 0), scale, 1.0)
    q = [[r[i][j] / s for j in range(3)] for i in range(3)]
    det_scaled = (
        q[0][0] * (q[1][1] * q[2][2] - q[1][2] * q[2][1])
        - q[0][1] * (q[1][0] * q[2][2] - q[1][2] * q[2][0])
        + q[0][2] * (q[1][0] * q[2][1] - q[1][1] * q[2][0])
    )
    dev = xp.where(finite & xp.isnan(dev), xp.inf, dev)  # inf - inf in the products of huge entries
    det = det_scaled * s * s * s  # may overflow to +-inf for huge entries: only reported
    status = xp.where(
        ~finite, NONFINITE,
        xp.where(det_scaled < 0, REFLECTION, xp.where(~(dev <= tol), NOT_ORTHOGONAL, OK)),
    )
    return status, det, dev


def surely_ok(xp: Any, m: NumericArray, tol: float) -> NumericArray:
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


def raise_for_rows(
    rows: np.ndarray, status: np.ndarray, det: np.ndarray, dev: np.ndarray,
    batch: tuple[int, ...], invalid: str, tol: float, name: str = "matrix",
) -> None:
    """Raise for the first rejected row (not for NaN/inf rows) unless ``invalid == "nan"``.

    ``rows`` are the flat indices (into ``batch``) of the rows that ``status``, ``det`` and
    ``dev`` describe; the message names the row as ``name[i, j]``.
    """
    rejected = np.flatnonzero((status != OK) & (status != NONFINITE))
    if invalid == "nan" or rejected.size == 0:
        return
    k = int(rejected[0])
    i = int(rows[k])
    where = f"{name}[{', '.join(str(int(v)) for v in np.unravel_index(i, batch))}]" if batch else name
    detail = f"det = {float(det[k]):.6g}, max |R R^T - I| = {float(dev[k]):.3g}"
    if not (math.isfinite(float(det[k])) and math.isfinite(float(dev[k]))):
        detail += " (its entries are too large for a rotation, whose entries are at most 1)"
    total = math.prod(batch)
    more = f" ({rejected.size} of {total} rows are not rotations)" if total > 1 else ""
    raise ValueError(
        f"{where} {REASONS[int(status[k])]}: {detail}; expected a rotation matrix (det +1, "
        f"max |R R^T - I| <= {tol:g}){more}. Pass invalid='nan' to get NaN for such rows instead"
        f"{'' if int(status[k]) == REFLECTION else ', or project noisy matrices with eulerlab.so3.project'}."
    )


def invalid_rows(xp: Any, m: NumericArray, tol: float, invalid: str, name: str = "matrix") -> NumericArray:
    """Judge every row of (..., 3, 3) ``m``: raise (``invalid="raise"``) for the first one that
    is a reflection or further than ``tol`` from orthogonal, and return the (...) boolean mask
    of the rows that are not rotations (those, and NaN/inf rows), for the caller to set to NaN.

    numpy: a cheap vectorised screen, then the exact check on the rows it did not clear. jax:
    the exact check on every row; under tracing nothing can be raised (the mask still works).
    """
    batch = tuple(m.shape[:-2])
    if xp is np:
        flat = m.reshape(-1, 3, 3)
        bad = np.zeros(flat.shape[0], dtype=bool)
        with np.errstate(all="ignore"):
            suspects = np.flatnonzero(~surely_ok(np, flat, tol))
            if suspects.size:
                status, det, dev = matrix_status(np, flat[suspects], tol)
                raise_for_rows(suspects, status, det, dev, batch, invalid, tol, name)
                bad[suspects[status != OK]] = True
        return bad.reshape(batch)
    status, det, dev = matrix_status(xp, m, tol)
    if not _backend.is_tracer(m):
        st, dt, dv = (np.asarray(v).reshape(-1) for v in (status, det, dev))
        raise_for_rows(np.arange(st.size), st, dt, dv, batch, invalid, tol, name)
    return status != OK
