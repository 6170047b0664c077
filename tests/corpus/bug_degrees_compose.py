"""Declares radians but compose converts its input as if it were degrees."""

from __future__ import annotations

import numpy as np

import eulerlab

EXPECTED_FAMILY = "convention"
convention = "ZYX"
batched = True


def compose(a: np.ndarray) -> np.ndarray:
    return eulerlab.compose(np.radians(a), "ZYX")
