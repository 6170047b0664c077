"""decompose answers four numbers for a three-angle sequence."""
import numpy as np

from ._base import decompose as _decompose

convention = "ZYX"


def decompose(matrix):
    return np.append(_decompose(matrix), 0.0)
