"""Euler angles from a quaternion as many projects write it: yaw-pitch-roll (intrinsic ZYX) from a
(w, x, y, z) quaternion by the three textbook formulas, the sine clamped, and no lock branch and no
normalisation. The docs point eulerlab at it: ``eulerlab check examples/my_quaternion.py`` finds
atan2(0, 0) at the lock and what a drifted norm does there."""

import numpy as np

convention = "ZYX"  # angles (yaw, pitch, roll) in radians
quaternion_layout = "wxyz"
batched = True  # takes (n, 4) quaternions, returns (n, 3) angles


def from_quaternion(q):
    w, x, y, z = np.asarray(q, dtype=float).T
    yaw = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    pitch = np.arcsin(np.clip(2 * (w * y - x * z), -1.0, 1.0))
    roll = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    return np.stack([yaw, pitch, roll], axis=-1)
