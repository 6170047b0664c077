"""transforms3d's mat2euler: the lock branch only when cy = hypot(r11, r21) <= 4 eps. Near-lock
matrices whose small entries are rounding noise (products, quaternions) pass the test, and the
outer angles are read from noise: errors up to 1e-1."""

from __future__ import annotations

import math

import numpy as np

from ._common import check_rotation, compose_zyx

EXPECTED_FAMILY = "round-trip"
convention = "ZYX"
batched = False
_EPS4 = 4 * np.finfo(float).eps


def compose(a: np.ndarray) -> np.ndarray:
    return compose_zyx(a)


def decompose(m: np.ndarray) -> np.ndarray:
    r = check_rotation(m)
    cy = math.hypot(r[0, 0], r[1, 0])
    if cy > _EPS4:
        return np.array([math.atan2(r[1, 0], r[0, 0]), math.atan2(-r[2, 0], cy), math.atan2(r[2, 1], r[2, 2])])
    return np.array([math.atan2(-r[0, 1], r[1, 1]), math.atan2(-r[2, 0], cy), 0.0])
