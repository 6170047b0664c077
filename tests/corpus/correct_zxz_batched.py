"""A careful batched ZXZ (proper Euler) implementation in numpy, threshold-free. Must pass every
property."""

from __future__ import annotations

import numpy as np

from ._common import check_rotation

convention = "ZXZ"
batched = True


def compose(a: np.ndarray) -> np.ndarray:
    a = np.asarray(a, dtype=float)
    c1, c2, c3 = np.cos(a[:, 0]), np.cos(a[:, 1]), np.cos(a[:, 2])
    s1, s2, s3 = np.sin(a[:, 0]), np.sin(a[:, 1]), np.sin(a[:, 2])
    rows = [
        [c1 * c3 - s1 * c2 * s3, -c1 * s3 - s1 * c2 * c3, s1 * s2],
        [s1 * c3 + c1 * c2 * s3, c1 * c2 * c3 - s1 * s3, -c1 * s2],
        [s2 * s3, s2 * c3, c2],
    ]
    return np.stack([np.stack(r, axis=-1) for r in rows], axis=-2)


def decompose(m: np.ndarray) -> np.ndarray:
    r = check_rotation(m)
    h = np.sqrt(0.5 * (r[:, 0, 2] ** 2 + r[:, 1, 2] ** 2 + r[:, 2, 0] ** 2 + r[:, 2, 1] ** 2))
    a2 = np.arctan2(h, r[:, 2, 2])
    s, c = r[:, 2, 0], r[:, 2, 1]  # a3 = atan2(s, c)
    c = np.where((s == 0) & (c == 0), 1.0, c)  # exact lock: third angle 0
    scale = np.maximum(np.abs(c), np.abs(s))
    s, c = s / scale, c / scale
    a3 = np.arctan2(s, c)
    upper = r[:, 2, 2] >= 0
    # c2 >= 0: (1 + c2)(sin, cos)(a1 + a3); else (1 - c2)(sin, cos)(a1 - a3)
    y = np.where(upper, r[:, 1, 0] - r[:, 0, 1], r[:, 1, 0] + r[:, 0, 1])
    x = np.where(upper, r[:, 0, 0] + r[:, 1, 1], r[:, 0, 0] - r[:, 1, 1])
    sign = np.where(upper, 1.0, -1.0)  # a1 = C - sign * a3
    a1 = np.arctan2(y * c - sign * x * s, x * c + sign * y * s)
    out = np.stack([a1, a2, a3], axis=-1)
    return np.where(np.isfinite(r).all(axis=(1, 2))[:, None], out, np.nan)
