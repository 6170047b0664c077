"""ZYX from a (w, x, y, z) quaternion by the three textbook atan2/asin formulas, clamped, with no
lock branch (kornia's euler_from_quaternion, kornia #3950): at the lock both arguments of the first
and third atan2 are zero up to rounding, so those angles are atan2 of rounding noise, and the
rotation is wrong."""

from __future__ import annotations

import numpy as np

EXPECTED_FAMILY = "round-trip"
convention = "ZYX"
quaternion_layout = "wxyz"
batched = True


def from_quaternion(q: np.ndarray) -> np.ndarray:
    q = np.asarray(q, dtype=float)
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    w, x, y, z = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    roll = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2 * (w * y - z * x), -1.0, 1.0))
    yaw = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return np.stack([yaw, pitch, roll], axis=-1)
