"""Declares extrinsic "xyz" but implements intrinsic "XYZ" (the upper/lower-case mix-up that
MuJoCo's eulerseq documents as the opposite of scipy's)."""

from __future__ import annotations

import numpy as np

import eulerlab

EXPECTED_FAMILY = "convention"
convention = "xyz"
batched = True


def compose(a: np.ndarray) -> np.ndarray:
    return eulerlab.compose(a, "XYZ")


def decompose(m: np.ndarray) -> np.ndarray:
    return eulerlab.decompose(m, "XYZ")
