"""Correct but slow: 1 ms a call, and 0.3 s on its first call (a warm-up, as a JIT compiler's).
Slowness is not a hang: it must pass everything a correct implementation passes."""
import time

from ._base import compose as _compose
from ._base import decompose as _decompose

convention = "ZYX"
_first = [True]


def _wait() -> None:
    time.sleep(0.3 if _first[0] else 0.001)
    _first[0] = False


def compose(angles):
    _wait()
    return _compose(angles)


def decompose(matrix):
    _wait()
    return _decompose(matrix)
