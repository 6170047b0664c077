"""Correct, except that its first call writes 200 MB on stderr (in 8 MiB writes), and on NaN input
decompose says its last words on stderr and exits with status 3."""
import os
import sys

from ._base import decompose as _decompose
from ._base import has_nan

convention = "ZYX"
FLOOD_BYTES = 200 << 20
_flooded = [False]


def decompose(matrix):
    if not _flooded[0]:
        _flooded[0] = True
        block = (b"x" * 1023 + b"\n") * 8192
        for _ in range(FLOOD_BYTES // len(block)):
            sys.stderr.buffer.write(block)
        sys.stderr.flush()
    if has_nan(matrix):
        sys.stderr.write("flooded, and these are my last words\n")
        sys.stderr.flush()
        os._exit(3)
    return _decompose(matrix)
