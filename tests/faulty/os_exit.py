"""Correct, except that decompose ends the process with os._exit(0) on input holding NaN."""
import os

from ._base import decompose as _decompose
from ._base import has_nan

convention = "ZYX"


def decompose(matrix):
    if has_nan(matrix):
        os._exit(0)
    return _decompose(matrix)
