"""Eigen's eulerAngles: the first angle confined to [0, pi] by taking the other triple of the
class, so the Tait–Bryan middle angle leaves [-pi/2, pi/2]. Right rotations, wrong range."""

from __future__ import annotations

import numpy as np

import eulerlab
from eulerlab import ambiguity

EXPECTED_FAMILY = "range"
convention = "ZYX"
batched = True


def compose(a: np.ndarray) -> np.ndarray:
    return eulerlab.compose(a, "ZYX")


def decompose(m: np.ndarray) -> np.ndarray:
    a = eulerlab.decompose(m, "ZYX")
    return np.where((a[:, 0] < 0)[:, None], ambiguity.alternate(a, "ZYX"), a)
