"""Correct but slow (3 ms a call): slowness is not a hang, and it must pass everything a correct
implementation passes."""
import time

from ._base import compose as _compose
from ._base import decompose as _decompose

convention = "ZYX"


def compose(angles):
    time.sleep(0.003)
    return _compose(angles)


def decompose(matrix):
    time.sleep(0.003)
    return _decompose(matrix)
