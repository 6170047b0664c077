"""Correct, except that decompose dereferences a null pointer (SIGSEGV, as a C extension might)
on input holding NaN."""
import ctypes

from ._base import decompose as _decompose
from ._base import has_nan

convention = "ZYX"


def decompose(matrix):
    if has_nan(matrix):
        ctypes.string_at(0)
    return _decompose(matrix)
