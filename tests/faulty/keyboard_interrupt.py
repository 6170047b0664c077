"""Correct, except that decompose raises KeyboardInterrupt on input holding NaN."""
from ._base import decompose as _decompose
from ._base import has_nan

convention = "ZYX"


def decompose(matrix):
    if has_nan(matrix):
        raise KeyboardInterrupt
    return _decompose(matrix)
