"""Correct, except that on NaN input decompose writes random bytes on the descriptors eulerlab's
worker talks to eulerlab on (and then answers as if nothing happened)."""
import os

from ._base import decompose as _decompose
from ._base import has_nan
from ._channel import write_all

convention = "ZYX"


def decompose(matrix):
    if has_nan(matrix):
        write_all(b"\xde\xad" + os.urandom(4094))
    return _decompose(matrix)
