"""Textbook ZYX with arcsin(-r31) unclamped: rounding puts |r31| a hair above 1 near the lock,
and the middle angle becomes NaN (pytorch3d, jaxlie)."""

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
    with np.errstate(invalid="ignore"):
        theta = np.arcsin(-r[:, 2, 0])
    lock = np.cos(theta) < 1e-12
    a1 = np.where(lock, np.arctan2(-r[:, 0, 1], r[:, 1, 1]), np.arctan2(r[:, 1, 0], r[:, 0, 0]))
    a3 = np.where(lock, 0.0, np.arctan2(r[:, 2, 1], r[:, 2, 2]))
    return np.stack([a1, theta, a3], axis=-1)
