"""Dying with eulerlab: what a child process does before its program runs (Linux).

It unblocks SIGINT and SIGTERM (held in the thread that started it, and a blocked signal mask
survives ``exec``), arms ``PR_SET_PDEATHSIG`` with SIGKILL, so the kernel kills it when the thread
that started it ends, however eulerlab ends (``kill -9`` included), and exits at once if eulerlab
ended before the signal was armed (a signal armed too late would never come).

The child runs it itself, first thing (:func:`arm_from_environment`), with eulerlab's pid in
:data:`PARENT_ENV`: eulerlab's own worker (:mod:`eulerlab.targets._worker`), and for a program
eulerlab did not write (an ``exec:`` program, an adapter) the small Python program that then
executes it in its place (``_supervisor._EXEC_ARMED``, which loads this file by its path). So the
child is started without a ``preexec_fn``, and Python starts it with ``vfork``: a fork of a big
process (jax loaded: 300 MB to 1 GB) copied its page tables and faulted its pages back in the
child, 20 to 80 ms a start (measured 2026-12-25), and a ``fork`` of a process with threads can
deadlock (jax warns of it). :func:`die_with` is the ``preexec_fn`` where no Python runs that program
(``sys.executable`` empty). Imports nothing of ours, so that it loads as a file of its own.
"""

from __future__ import annotations

import ctypes
import os
import signal
import sys
from collections.abc import Callable

__all__ = ["PARENT_ENV", "arm_from_environment", "die_with"]

#: the environment variable that gives a self-arming child eulerlab's pid
PARENT_ENV = "EULERLAB_PARENT_PID"
_PR_SET_PDEATHSIG = 1


def _prctl() -> Callable[..., int] | None:
    """libc's ``prctl`` (Linux), looked up once, before any fork; None elsewhere."""
    if not sys.platform.startswith("linux"):
        return None
    try:
        fn = ctypes.CDLL(None, use_errno=True).prctl
    except (OSError, AttributeError):
        return None
    fn.argtypes = [ctypes.c_int, ctypes.c_ulong, ctypes.c_ulong, ctypes.c_ulong, ctypes.c_ulong]
    fn.restype = ctypes.c_int
    return fn


_PRCTL = _prctl()


def die_with(parent: int) -> Callable[[], None]:
    """What the child runs before its program: SIGINT and SIGTERM unblocked, SIGKILL armed for when
    ``parent`` ends, and an exit at once if it ended already. Async-signal-safe enough for a
    ``preexec_fn``: one mask change, one prctl, one getppid."""
    prctl = _PRCTL
    kill = int(signal.SIGKILL)

    def setup() -> None:
        if hasattr(signal, "pthread_sigmask"):
            signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT, signal.SIGTERM})
        if prctl is not None:
            prctl(_PR_SET_PDEATHSIG, kill, 0, 0, 0)
            if os.getppid() != parent:
                os._exit(1)

    return setup


def arm_from_environment() -> None:
    """:func:`die_with` the pid in :data:`PARENT_ENV` (removed, so the target's processes do not
    inherit it); nothing when it is not set (the child was armed by its ``preexec_fn``)."""
    parent = os.environ.pop(PARENT_ENV, None)
    if parent is not None:
        die_with(int(parent))()
