"""Correct, except that decompose segfaults on every exact gimbal-lock matrix (|r31| == 1): many
rows of one batch kill the worker, so the engine must give up on that batch, not restart forever."""
import ctypes

import numpy as np

from ._base import decompose as _decompose

convention = "ZYX"


def decompose(matrix):
    if abs(float(np.asarray(matrix, dtype=float)[2, 0])) == 1.0:
        ctypes.string_at(0)
    return _decompose(matrix)
