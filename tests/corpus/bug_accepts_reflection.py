"""Right everywhere, but never checks det: a reflection comes back as finite angles."""

from __future__ import annotations

import numpy as np

import eulerlab
from eulerlab import _kernels

EXPECTED_FAMILY = "robustness"
convention = "YXZ"
batched = True


def compose(a: np.ndarray) -> np.ndarray:
    return eulerlab.compose(a, "YXZ")


def decompose(m: np.ndarray) -> np.ndarray:
    m = np.asarray(m, dtype=float)
    return np.stack(_kernels.decompose_angles(np, m, eulerlab.convention("YXZ")), axis=-1)
