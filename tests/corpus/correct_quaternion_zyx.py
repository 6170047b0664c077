"""A careful scalar ZYX on quaternions (w, x, y, z) only, no compose or decompose: from_quaternion
normalises, refuses the zero quaternion, then decomposes the matrix of q / |q| as
correct_zyx_scalar does (threshold-free); to_quaternion multiplies the half-angle quaternions.
Must pass every property."""

from __future__ import annotations

import numpy as np

from ._common import matrix_of_wxyz, unit_wxyz, wxyz_of_zyx
from .correct_zyx_scalar import decompose as _decompose_matrix

convention = "ZYX"
quaternion_layout = "wxyz"
batched = False


def from_quaternion(q: np.ndarray) -> np.ndarray:
    q = np.asarray(q, dtype=float)
    if not np.isfinite(q).all():
        return np.full(3, np.nan)
    return _decompose_matrix(matrix_of_wxyz(unit_wxyz(q)))


def to_quaternion(a: np.ndarray) -> np.ndarray:
    return wxyz_of_zyx(a)
