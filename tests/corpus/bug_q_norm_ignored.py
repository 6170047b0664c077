"""ZYX from a (w, x, y, z) quaternion, clamped and with a lock branch, but never normalised (kornia
#3953): the formulas hold for unit quaternions only, so the drift of an integrator (1 +- 1e-7)
passes, and a quaternion of any other norm (a weighted sum, a raw filter state) gives the angles of
another rotation, silently."""

from __future__ import annotations

import numpy as np

EXPECTED_FAMILY = "robustness"
convention = "ZYX"
quaternion_layout = "wxyz"
batched = True


def from_quaternion(q: np.ndarray) -> np.ndarray:
    q = np.asarray(q, dtype=float)
    w, x, y, z = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    r20 = np.clip(2 * (x * z - w * y), -1.0, 1.0)
    pitch = np.arcsin(-r20)
    lock = np.abs(r20) >= 1.0 - 1e-15
    r01, r11 = 2 * (x * y - w * z), 1 - 2 * (x * x + z * z)
    yaw = np.where(lock, np.arctan2(-r01, r11), np.arctan2(2 * (x * y + w * z), 1 - 2 * (y * y + z * z)))
    roll = np.where(lock, 0.0, np.arctan2(2 * (y * z + w * x), 1 - 2 * (x * x + y * y)))
    return np.stack([yaw, pitch, roll], axis=-1)
