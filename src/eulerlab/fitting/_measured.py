"""Measured matrices as the fitting functions take them: the shape and dtype checks, and the
per-row screen that decides which rows are fitted (``fit`` flags the others in its status;
``search`` and ``posterior``, which take one matrix, refuse them)."""

from __future__ import annotations

from typing import Any

import numpy as np

from .. import _args
from .._validation import NONFINITE, OK, REFLECTION, matrix_status

__all__ = ["FAR_FROM_ROTATION", "measured_matrices", "one_rotation", "row_status"]

#: rows further than this from orthogonal (max |M M^T - I|) are not fitted
FAR_FROM_ROTATION = 0.25


def row_status(m: np.ndarray) -> np.ndarray:
    """(n,) "ok" or why row i of (n, 3, 3) ``m`` is not fitted: "non-finite", "reflection (det <=
    0)" or "far from a rotation (...)". The checks are those of :func:`eulerlab.decompose` (safe
    for huge entries: 1e200 R is far from a rotation, not an overflow) with ``FAR_FROM_ROTATION``;
    a singular matrix (det 0, e.g. the zero matrix) is far from a rotation."""
    with np.errstate(all="ignore"):
        code, _, _ = matrix_status(np, m, FAR_FROM_ROTATION)
    status = np.full(m.shape[0], f"far from a rotation (max |M M^T - I| > {FAR_FROM_ROTATION})", dtype=object)
    status[code == OK] = "ok"
    status[code == NONFINITE] = "non-finite"
    status[code == REFLECTION] = "reflection (det <= 0)"
    return status


def measured_matrices(name: str, value: Any, *, single: bool = True) -> np.ndarray:
    """``value`` as a float64 array of measured matrices, shape (3, 3) (or (n, 3, 3) unless
    ``single``), with the same dtype and shape checks as everywhere (ValueError naming it)."""
    m = _args.real_array(name, value, (3, 3), ndim=(2,) if single else (2, 3))
    return m.astype(np.float64, copy=False)


def one_rotation(value: Any, what: str) -> np.ndarray:
    """One measured (3, 3) matrix for ``what`` (search, posterior): refused, like the rows that
    :func:`~eulerlab.fitting.fit` flags, when it is not finite, a reflection, or far from a rotation."""
    m = _args.real_array("matrix", value)
    if m.shape != (3, 3):
        raise ValueError(f"{what} takes one (3, 3) matrix, got shape {m.shape}; fit a batch with fit()")
    m = m.astype(np.float64, copy=False)
    status = row_status(m[None])[0]
    if status != "ok":
        raise ValueError(
            f"{what} needs a measured rotation, but the matrix is {status}: {np.array2string(m, precision=6)}; "
            f"expected finite entries, det > 0 and max |M M^T - I| <= {FAR_FROM_ROTATION} (as fit flags). "
            "Fix the sign of a reflection, or fit a batch with fit(), which reports such rows in its status")
    return m
