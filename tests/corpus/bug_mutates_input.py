"""Re-normalises the rows of its input in place before decomposing: the caller's array changes."""

from __future__ import annotations

import numpy as np

import eulerlab

EXPECTED_FAMILY = "robustness"
convention = "XYZ"
batched = True


def compose(a: np.ndarray) -> np.ndarray:
    return eulerlab.compose(a, "XYZ")


def decompose(m: np.ndarray) -> np.ndarray:
    if isinstance(m, np.ndarray) and m.flags.writeable:
        m /= np.linalg.norm(m, axis=-1, keepdims=True)
        return eulerlab.decompose(m, "XYZ")
    return eulerlab.decompose(np.asarray(m) / np.linalg.norm(m, axis=-1, keepdims=True), "XYZ")
