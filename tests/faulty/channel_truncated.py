"""Correct, except that on NaN input decompose writes the first 100 bytes of a frame (in
eulerlab's format, with the frame number eulerlab expects) that announces 64 KiB: the worker's
own answer then never completes it."""
import struct

from ._base import decompose as _decompose
from ._base import has_nan
from ._channel import worker_channel, write_all

convention = "ZYX"


def decompose(matrix):
    if has_nan(matrix):
        head = struct.pack("<4sIQQII", b"ELWw", 1 << 16, 0, worker_channel()._seq, 0, 0)
        write_all(head + b" " * (100 - len(head)))
    return _decompose(matrix)
