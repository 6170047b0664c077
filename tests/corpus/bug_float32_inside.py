"""Computes in float32 internally (a GPU port): the answers are right to 1e-7 only."""

from __future__ import annotations

import numpy as np

import eulerlab

EXPECTED_FAMILY = "precision"
convention = "zxy"
batched = True


def compose(a: np.ndarray) -> np.ndarray:
    return eulerlab.compose(np.asarray(a, dtype=np.float64), "zxy")


def decompose(m: np.ndarray) -> np.ndarray:
    return eulerlab.decompose(np.asarray(m, dtype=np.float32), "zxy").astype(np.float64)
