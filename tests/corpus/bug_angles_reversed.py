"""Declares intrinsic ZYX (yaw, pitch, roll) but takes and returns the angles in the reverse
order (roll, pitch, yaw), as a `rpy`-named API documented as ZYX does. Right rotations otherwise:
as declared with the angles reversed (that is extrinsic xyz) everything passes."""

from __future__ import annotations

import numpy as np

import eulerlab

EXPECTED_FAMILY = "convention"
convention = "ZYX"
batched = True


def compose(a: np.ndarray) -> np.ndarray:
    return eulerlab.compose(np.asarray(a, dtype=float)[..., ::-1], "ZYX")


def decompose(m: np.ndarray) -> np.ndarray:
    return eulerlab.decompose(m, "ZYX")[..., ::-1]
