"""A frame-rotation library documented as active and in radians: its matrices are the transposes
(passive rotations) and its angles are degrees, in both directions alike. One misreading of the
convention, two corrections (transpose and unit); read that way, everything passes."""

from __future__ import annotations

import numpy as np

import eulerlab

EXPECTED_FAMILY = "convention"
convention = "YZX"
batched = True


def compose(a: np.ndarray) -> np.ndarray:
    return np.swapaxes(eulerlab.compose(np.asarray(a, dtype=float), "YZX", degrees=True), -1, -2)


def decompose(m: np.ndarray) -> np.ndarray:
    return eulerlab.decompose(np.swapaxes(np.asarray(m, dtype=float), -1, -2), "YZX", degrees=True)
