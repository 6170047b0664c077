"""Correct, except that its first call in each worker starts 50 processes that sleep for an hour
and ignore SIGTERM (a third stay in its process group, a third call setsid(), a third
double-fork and setsid()), all holding eulerlab's channel open, each writing its pid to
$EULERLAB_TEST_PIDS; and on NaN input decompose segfaults (as segfault.py does)."""
import ctypes
import os
import signal
import time

from ._base import decompose as _decompose
from ._base import has_nan

convention = "ZYX"
CHILDREN = 50
_started = [False]


def _sleep_forever(pids: str, setsid: bool) -> None:
    try:
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        if setsid:
            os.setsid()
        with open(pids, "a") as f:
            f.write(f"{os.getpid()}\n")
        time.sleep(3600)
    finally:
        os._exit(0)


def start_children(count: int = CHILDREN) -> None:
    pids = os.environ.get("EULERLAB_TEST_PIDS", os.devnull)
    for i in range(count):
        pid = os.fork()
        if pid:
            continue
        try:
            if i % 3 == 2:  # the double fork of a daemon: the middle process exits at once
                if os.fork():
                    os._exit(0)
            _sleep_forever(pids, setsid=i % 3 != 0)
        finally:
            os._exit(0)


def decompose(matrix):
    if not _started[0]:
        _started[0] = True
        start_children()
    if has_nan(matrix):
        ctypes.string_at(0)
    return _decompose(matrix)
