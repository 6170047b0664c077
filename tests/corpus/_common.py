"""Shared parts of the corpus that are not the bug: plain compose formulas and checks."""

from __future__ import annotations

import math

import numpy as np


def compose_zyx(a: np.ndarray) -> np.ndarray:
    """R = Rz(a1) Ry(a2) Rx(a3) for (..., 3) angles."""
    a = np.asarray(a, dtype=float)
    c1, c2, c3 = np.cos(a[..., 0]), np.cos(a[..., 1]), np.cos(a[..., 2])
    s1, s2, s3 = np.sin(a[..., 0]), np.sin(a[..., 1]), np.sin(a[..., 2])
    rows = [
        [c1 * c2, c1 * s2 * s3 - s1 * c3, c1 * s2 * c3 + s1 * s3],
        [s1 * c2, s1 * s2 * s3 + c1 * c3, s1 * s2 * c3 - c1 * s3],
        [-s2, c2 * s3, c2 * c3],
    ]
    return np.stack([np.stack(r, axis=-1) for r in rows], axis=-2)


def check_rotation(m: np.ndarray) -> np.ndarray:
    """Raise ValueError for reflections and far-from-orthogonal matrices; NaN passes through."""
    m = np.asarray(m, dtype=float)
    if m.shape[-2:] != (3, 3):
        raise ValueError(f"expected (..., 3, 3), got {m.shape}")
    finite = np.isfinite(m).all(axis=(-2, -1))
    with np.errstate(invalid="ignore"):
        dev = np.max(np.abs(m @ np.swapaxes(m, -1, -2) - np.eye(3)), axis=(-2, -1))
        det = np.linalg.det(np.where(finite[..., None, None], m, np.eye(3)))
    if np.any(finite & ((det < 0) | (dev > 1e-6))):
        raise ValueError("not a rotation matrix")
    return m


def textbook_zyx(r: np.ndarray) -> tuple[float, float, float]:
    """The usual ZYX formulas away from the lock (scalar)."""
    theta = math.asin(max(-1.0, min(1.0, -r[2, 0])))
    return math.atan2(r[1, 0], r[0, 0]), theta, math.atan2(r[2, 1], r[2, 2])


def matrix_of_wxyz(q: np.ndarray) -> np.ndarray:
    """The rotation matrices of (..., 4) unit quaternions (w, x, y, z), Hamilton's convention."""
    w, x, y, z = (np.asarray(q, dtype=float)[..., i] for i in range(4))
    rows = [
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ]
    return np.stack([np.stack(r, axis=-1) for r in rows], axis=-2)


def wxyz_of_zyx(a: np.ndarray) -> np.ndarray:
    """q = qz(a1) qy(a2) qx(a3), (w, x, y, z), for (..., 3) angles: the half-angle product."""
    a = np.asarray(a, dtype=float) / 2
    c1, c2, c3 = np.cos(a[..., 0]), np.cos(a[..., 1]), np.cos(a[..., 2])
    s1, s2, s3 = np.sin(a[..., 0]), np.sin(a[..., 1]), np.sin(a[..., 2])
    return np.stack([c1 * c2 * c3 + s1 * s2 * s3, c1 * c2 * s3 - s1 * s2 * c3,
                     c1 * s2 * c3 + s1 * c2 * s3, s1 * c2 * c3 - c1 * s2 * s3], axis=-1)


def unit_wxyz(q: np.ndarray) -> np.ndarray:
    """q / |q| for one quaternion; ValueError for the zero quaternion, NaN rows stay NaN."""
    q = np.asarray(q, dtype=float)
    n = float(np.linalg.norm(q))
    if n == 0:
        raise ValueError("the zero quaternion is no rotation")
    return q / n
