"""compose returns the transpose: a passive (frame) rotation where an active one is declared."""

from __future__ import annotations

import numpy as np

import eulerlab

EXPECTED_FAMILY = "convention"
convention = "zyz"
batched = True


def compose(a: np.ndarray) -> np.ndarray:
    return np.swapaxes(eulerlab.compose(a, "zyz"), -1, -2)


def decompose(m: np.ndarray) -> np.ndarray:
    return eulerlab.decompose(m, "zyz")
