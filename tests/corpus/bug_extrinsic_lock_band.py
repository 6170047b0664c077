"""Declares intrinsic ZYX but implements extrinsic zyx (R = Rx(a3) Ry(a2) Rz(a1)), and its lock
branch starts at cos(pitch) < 1e-3 (the third angle is set to 0 there): read as zyx, the rotation
is still up to 1e-3 wrong near the lock. The convention is the root cause of most failures; the
band is what is left under the identified convention."""

from __future__ import annotations

import numpy as np

from ._common import check_rotation, compose_zyx

EXPECTED_FAMILY = "convention"
convention = "ZYX"
batched = True
_BAND = 1e-3


def compose(a: np.ndarray) -> np.ndarray:
    return np.swapaxes(compose_zyx(-np.asarray(a, dtype=float)), -1, -2)  # Rx(a3) Ry(a2) Rz(a1)


def decompose(m: np.ndarray) -> np.ndarray:
    n = np.swapaxes(check_rotation(m), -1, -2)  # = Rz(-a1) Ry(-a2) Rx(-a3): intrinsic ZYX of -a
    cy = np.hypot(n[:, 0, 0], n[:, 1, 0])
    lock = cy < _BAND
    b2 = np.arctan2(-n[:, 2, 0], cy)
    b1 = np.where(lock, np.arctan2(-n[:, 0, 1], n[:, 1, 1]), np.arctan2(n[:, 1, 0], n[:, 0, 0]))
    b3 = np.where(lock, 0.0, np.arctan2(n[:, 2, 1], n[:, 2, 2]))
    out = -np.stack([b1, b2, b3], axis=-1)
    return np.where(np.isfinite(n).all(axis=(1, 2))[:, None], out, np.nan)
