"""glam-style proper Euler: the middle angle returned in [-pi, 0] for ZXZ (the other triple)."""

from __future__ import annotations

import numpy as np

import eulerlab
from eulerlab import ambiguity

EXPECTED_FAMILY = "range"
convention = "ZXZ"
batched = True


def compose(a: np.ndarray) -> np.ndarray:
    return eulerlab.compose(a, "ZXZ")


def decompose(m: np.ndarray) -> np.ndarray:
    return ambiguity.alternate(eulerlab.decompose(m, "ZXZ"), "ZXZ")
