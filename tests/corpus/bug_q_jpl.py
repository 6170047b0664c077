"""A careful ZYX on (w, x, y, z) quaternions in the JPL convention (Trawny & Roumeliotis), declared as
Hamilton's: the JPL quaternion with the same components is the inverse rotation, so every answer is
the angles of R^T (the suite names the handedness)."""

from __future__ import annotations

import numpy as np

from .correct_quaternion_zyx import from_quaternion as _from_wxyz
from .correct_quaternion_zyx import to_quaternion as _to_wxyz

EXPECTED_FAMILY = "convention"
convention = "ZYX"
quaternion_layout = "wxyz"
batched = False


def _conjugate(q: np.ndarray) -> np.ndarray:
    return np.asarray(q, dtype=float) * np.array([1.0, -1.0, -1.0, -1.0])


def from_quaternion(q: np.ndarray) -> np.ndarray:
    return _from_wxyz(_conjugate(q))


def to_quaternion(a: np.ndarray) -> np.ndarray:
    return _conjugate(_to_wxyz(a))
