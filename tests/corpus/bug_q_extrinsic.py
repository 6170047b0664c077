"""A careful quaternion path that declares intrinsic XYZ but follows extrinsic xyz, as PlayCanvas's
``Quat.getEulerAngles`` does (its documentation says XYZ): the angles come out in the order of the
other kind of rotation. Extrinsic xyz is intrinsic ZYX with the angles reversed, so the member is
correct_quaternion_zyx read backwards (the suite names the sequence it does follow)."""

from __future__ import annotations

import numpy as np

from .correct_quaternion_zyx import from_quaternion as _zyx_from
from .correct_quaternion_zyx import to_quaternion as _zyx_to

EXPECTED_FAMILY = "convention"
convention = "XYZ"
quaternion_layout = "wxyz"
batched = False


def from_quaternion(q: np.ndarray) -> np.ndarray:
    return _zyx_from(q)[::-1].copy()


def to_quaternion(a: np.ndarray) -> np.ndarray:
    return _zyx_to(np.asarray(a, dtype=float)[::-1])
