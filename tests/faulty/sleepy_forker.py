"""Correct but slow (0.05 s a call), and its first call starts 6 processes that sleep for an hour
(as forker.py's: some setsid(), some double-fork): for interrupting a long check with SIGTERM."""
import time

from ._base import compose as _compose
from ._base import decompose as _decompose
from .forker import start_children

convention = "ZYX"
_started = [False]


def _wait() -> None:
    if not _started[0]:
        _started[0] = True
        start_children(6)
    time.sleep(0.05)


def compose(angles):
    _wait()
    return _compose(angles)


def decompose(matrix):
    _wait()
    return _decompose(matrix)
