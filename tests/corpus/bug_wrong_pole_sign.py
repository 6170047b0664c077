"""nalgebra's euler_angles_ordered: at one pole (+pi/2) the locked combination gets the wrong
sign, so the rotation comes back wrong there (and right at the other pole)."""

from __future__ import annotations

import math

import numpy as np

from ._common import check_rotation, compose_zyx, textbook_zyx

EXPECTED_FAMILY = "round-trip"
convention = "ZYX"
batched = False


def compose(a: np.ndarray) -> np.ndarray:
    return compose_zyx(a)


def decompose(m: np.ndarray) -> np.ndarray:
    r = check_rotation(m)
    if math.hypot(r[0, 0], r[1, 0]) > 1e-14:
        return np.array(textbook_zyx(r))
    if r[2, 0] < 0:  # theta = +pi/2, where a1 = atan2(r23, r22): the sign of r23 is flipped
        return np.array([math.atan2(-r[1, 2], r[1, 1]), math.pi / 2, 0.0])
    return np.array([math.atan2(-r[0, 1], r[1, 1]), -math.pi / 2, 0.0])
