"""ZYX from a (w, x, y, z) quaternion with a half-angle lock branch (glam's to_euler, glam #500): at
the lock the first angle is 2 atan2(z, w), which is the right rotation but lies in (-2 pi, 2 pi],
outside the declared (-pi, pi]."""

from __future__ import annotations

import numpy as np

EXPECTED_FAMILY = "range"
convention = "ZYX"
quaternion_layout = "wxyz"
batched = True


def from_quaternion(q: np.ndarray) -> np.ndarray:
    q = np.asarray(q, dtype=float)
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    w, x, y, z = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    sinp = np.clip(2 * (w * y - x * z), -1.0, 1.0)
    lock = np.abs(sinp) >= 1.0 - 1e-15
    yaw = np.where(lock, 2 * np.arctan2(z, w), np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)))
    roll = np.where(lock, 0.0, np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y)))
    return np.stack([yaw, np.where(lock, np.copysign(np.pi / 2, sinp), np.arcsin(sinp)), roll], axis=-1)
