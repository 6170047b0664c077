"""np.array(x, copy=False), as transforms3d does: NumPy 2 raises for lists and float32 input."""

from __future__ import annotations

import numpy as np

import eulerlab

EXPECTED_FAMILY = "robustness"
convention = "zyx"
batched = True


def compose(a: np.ndarray) -> np.ndarray:
    return eulerlab.compose(np.array(a, dtype=np.float64, copy=False), "zyx")


def decompose(m: np.ndarray) -> np.ndarray:
    return eulerlab.decompose(np.array(m, dtype=np.float64, copy=False), "zyx")
