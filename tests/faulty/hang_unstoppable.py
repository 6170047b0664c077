"""Correct, except that on NaN input decompose loops forever and swallows every exception, the
worker's timer included: only killing the process stops it."""
import time

from ._base import decompose as _decompose
from ._base import has_nan

convention = "ZYX"


def decompose(matrix):
    if has_nan(matrix):
        while True:
            try:
                time.sleep(0.05)
            except BaseException:  # noqa: BLE001, S110 - the point of this fault
                pass
    return _decompose(matrix)
