"""What the misbehaving targets share: a correct scalar ZYX implementation (eulerlab's own), and
the trigger most of them misbehave on (an input holding NaN, which the robustness properties send)."""

from __future__ import annotations

from typing import Any

import numpy as np

import eulerlab


def compose(angles: Any) -> np.ndarray:
    return eulerlab.compose(np.asarray(angles, dtype=float), "ZYX")


def decompose(matrix: Any) -> np.ndarray:
    return eulerlab.decompose(np.asarray(matrix, dtype=float), "ZYX", invalid="nan")


def has_nan(x: Any) -> bool:
    return bool(np.isnan(np.asarray(x, dtype=float)).any())
