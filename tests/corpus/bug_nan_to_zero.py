"""Cleans its input with nan_to_num: NaN in gives finite, wrong angles out."""

from __future__ import annotations

import numpy as np

import eulerlab

EXPECTED_FAMILY = "robustness"
convention = "ZYZ"
batched = True


def compose(a: np.ndarray) -> np.ndarray:
    return eulerlab.compose(np.nan_to_num(np.asarray(a, dtype=float)), "ZYZ")


def decompose(m: np.ndarray) -> np.ndarray:
    return eulerlab.decompose(np.nan_to_num(np.asarray(m, dtype=float), posinf=1.0, neginf=-1.0), "ZYZ",
                              invalid="nan")
