"""Correct, except that decompose never returns for input holding NaN."""
import time

from ._base import decompose as _decompose
from ._base import has_nan

convention = "ZYX"


def decompose(matrix):
    while has_nan(matrix):
        time.sleep(1)
    return _decompose(matrix)
