"""Snaps to the lock formula when |sin(pitch)| > 0.998 (cgmath): inside the band the third angle
is forced to 0, so rotations up to 3.6 degrees from the lock come back wrong by up to 1e-3."""

from __future__ import annotations

import math

import numpy as np

from ._common import check_rotation, compose_zyx

EXPECTED_FAMILY = "round-trip"
convention = "ZYX"
batched = False


def compose(a: np.ndarray) -> np.ndarray:
    return compose_zyx(a)


def decompose(m: np.ndarray) -> np.ndarray:
    r = check_rotation(m)
    s = -r[2, 0]
    if abs(s) > 0.998:
        theta = math.copysign(math.pi / 2, s)
        return np.array([math.atan2(-r[0, 1], r[1, 1]), theta, 0.0])
    return np.array([math.atan2(r[1, 0], r[0, 0]), math.asin(s), math.atan2(r[2, 1], r[2, 2])])
