"""decompose (no compose) answers wrong angles for about 1 in 3 inputs, but only the first time it
sees each input: a counterexample run again passes (it does not reproduce)."""
import zlib

import numpy as np

from ._base import decompose as _decompose

convention = "ZYX"
_seen: set[bytes] = set()


def decompose(matrix):
    key = np.ascontiguousarray(matrix, dtype=float).tobytes()
    first = key not in _seen
    _seen.add(key)
    out = _decompose(matrix)
    if first and zlib.crc32(key) % 3 == 0:
        return out + 0.5
    return out
