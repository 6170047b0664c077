"""A careful scalar ZYX implementation (math module only), threshold-free: the middle angle from
atan2 with a hypot, the combination the lock fixes from O(1) entries, the rest from cos-scaled
entries. Must pass every property."""

from __future__ import annotations

import math

import numpy as np

from ._common import check_rotation, compose_zyx

convention = "ZYX"
batched = False


def compose(a: np.ndarray) -> np.ndarray:
    return compose_zyx(a)


def decompose(m: np.ndarray) -> np.ndarray:
    r = check_rotation(m)
    if not np.isfinite(r).all():
        return np.full(3, np.nan)
    r = r.tolist()
    h = math.sqrt(0.5 * (r[0][0] ** 2 + r[1][0] ** 2 + r[2][1] ** 2 + r[2][2] ** 2))
    a2 = math.atan2(-r[2][0], h)
    c, s = r[2][2], r[2][1]  # cos-scaled: a3 = atan2(s, c)
    if c == 0 and s == 0:
        c = 1.0  # exact lock: third angle 0
    scale = max(abs(c), abs(s))
    c, s = c / scale, s / scale
    a3 = math.atan2(s, c)
    if -r[2][0] >= 0:  # (1 + s2) (sin, cos) (a1 - a3)
        y, x = r[1][2] - r[0][1], r[1][1] + r[0][2]
        a1 = math.atan2(y * c + x * s, x * c - y * s)  # a1 = (a1 - a3) + a3
    else:  # (1 - s2) (sin, cos) (a1 + a3)
        y, x = -(r[1][2] + r[0][1]), r[1][1] - r[0][2]
        a1 = math.atan2(y * c - x * s, x * c + y * s)  # a1 = (a1 + a3) - a3
    return np.array([a1, a2, a3])
