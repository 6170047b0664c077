"""A careful ZYX on quaternions that declares (w, x, y, z) but reads and writes (x, y, z, w), as
scipy and Eigen's storage order have it: every quaternion is read as another rotation (the suite
names the layout it does read)."""

from __future__ import annotations

import numpy as np

from .correct_quaternion_zyx import from_quaternion as _from_wxyz
from .correct_quaternion_zyx import to_quaternion as _to_wxyz

EXPECTED_FAMILY = "convention"
convention = "ZYX"
quaternion_layout = "wxyz"
batched = False


def from_quaternion(q: np.ndarray) -> np.ndarray:
    x, y, z, w = np.asarray(q, dtype=float)
    return _from_wxyz(np.array([w, x, y, z]))


def to_quaternion(a: np.ndarray) -> np.ndarray:
    w, x, y, z = _to_wxyz(a)
    return np.array([x, y, z, w])
