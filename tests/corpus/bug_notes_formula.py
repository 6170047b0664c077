"""The seed notes' algorithm for euler(alpha, theta, beta) = Rz(beta) Ry(theta) Rx(alpha): at the
lock it sets beta = 0 and alpha = atan2(r12, r13) for both signs; at theta = -pi/2 that is off by
pi (it must be atan2(-r12, -r13))."""

from __future__ import annotations

import math

import numpy as np

from ._common import check_rotation, compose_zyx

EXPECTED_FAMILY = "round-trip"
convention = "xyz"  # the notes' euler(alpha, theta, beta): extrinsic xyz in argument order
batched = False


def compose(a: np.ndarray) -> np.ndarray:
    alpha, theta, beta = a
    return compose_zyx([beta, theta, alpha])


def decompose(m: np.ndarray) -> np.ndarray:
    r = check_rotation(m)
    if abs(r[2, 0]) >= 1.0:  # the notes' "theta = +-pi/2" case
        theta = -math.copysign(math.pi / 2, r[2, 0])
        return np.array([math.atan2(r[0, 1], r[0, 2]), theta, 0.0])
    theta = math.asin(-r[2, 0])
    return np.array([math.atan2(r[2, 1], r[2, 2]), theta, math.atan2(r[1, 0], r[0, 0])])
