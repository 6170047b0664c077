"""Correct, except that on NaN input decompose writes the start of a frame in eulerlab's format
announcing a terabyte: eulerlab must not try to read (or allocate) it."""
import struct

from ._base import decompose as _decompose
from ._base import has_nan
from ._channel import write_all

convention = "ZYX"


def decompose(matrix):
    if has_nan(matrix):
        write_all(struct.pack("<4sIQQII", b"ELWw", 64, 1 << 40, 0, 0, 0))
    return _decompose(matrix)
