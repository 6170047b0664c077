"""No lock branch at all (jaxlie's as_rpy_radians): at an exact lock the cos-scaled entries are
zeros and atan2(0, 0) = 0 gives the wrong outer angles."""

from __future__ import annotations

import numpy as np

from ._common import check_rotation, compose_zyx

EXPECTED_FAMILY = "round-trip"
convention = "ZYX"
batched = True


def compose(a: np.ndarray) -> np.ndarray:
    return compose_zyx(a)


def decompose(m: np.ndarray) -> np.ndarray:
    r = check_rotation(m)
    theta = np.arcsin(np.clip(-r[:, 2, 0], -1.0, 1.0))
    return np.stack([np.arctan2(r[:, 1, 0], r[:, 0, 0]), theta, np.arctan2(r[:, 2, 1], r[:, 2, 2])], axis=-1)
