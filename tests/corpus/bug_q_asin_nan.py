"""ZYX from a (w, x, y, z) quaternion through its matrix entries, with a lock branch but arcsin of
an unclamped sine and no normalisation (PX4's Euler-from-quaternion, PX4 #19933): a quaternion whose
norm drifted to 1 + 1e-7, or one normalised in float32, puts 2 (w y - x z) above 1 at the lock and
the pitch is NaN."""

from __future__ import annotations

import numpy as np

EXPECTED_FAMILY = "robustness"
convention = "ZYX"
quaternion_layout = "wxyz"
batched = True


def from_quaternion(q: np.ndarray) -> np.ndarray:
    q = np.asarray(q, dtype=float)
    w, x, y, z = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    r20 = 2 * (x * z - w * y)
    with np.errstate(invalid="ignore"):
        pitch = np.arcsin(-r20)
    lock = np.abs(r20) >= 1.0 - 1e-15
    # at the lock the first angle takes the whole turn about the vertical, the third is 0
    r01, r11 = 2 * (x * y - w * z), 1 - 2 * (x * x + z * z)
    yaw = np.where(lock, np.arctan2(-r01, r11), np.arctan2(2 * (x * y + w * z), 1 - 2 * (y * y + z * z)))
    roll = np.where(lock, 0.0, np.arctan2(2 * (y * z + w * x), 1 - 2 * (x * x + y * y)))
    return np.stack([yaw, pitch, roll], axis=-1)
