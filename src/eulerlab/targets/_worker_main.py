"""The worker process that runs one Python implementation under test, isolated from eulerlab.

Started by :mod:`eulerlab.targets._worker` as ``python -c WORKER_PROGRAM``, which imports this
module without running the packages' ``__init__`` first and calls :func:`main`.
The protocol (:mod:`eulerlab.targets._frames`: authenticated frames, no pickle) runs over file
descriptors duplicated from stdin/stdout at start; fd 0 and 1 then point at /dev/null, so whatever
the target prints or reads cannot corrupt it (bytes it writes on the channel's descriptors
themselves are caught by the parent as bad frames). The first 32 bytes on stdin are the
channel's key. Each call of the target is guarded by an interval timer: a call that does not
return in time raises :class:`Hang` inside it (a target stuck in C code, or one that swallows the
exception, is killed by the parent instead). Everything the target raises, ``SystemExit`` and
``KeyboardInterrupt`` included, is a finding about the row that caused it; SIGINT is ignored
(Ctrl-C is the parent's). Before the target is imported the worker becomes a child subreaper
(Linux), so every process the target starts stays its descendant, even one that double-forks;
the parent kills them all with the worker, and a worker whose channel closes kills them itself.
"""

from __future__ import annotations

import contextlib
import copy
import ctypes
import math
import os
import signal
import sys
from collections.abc import Iterator
from typing import Any

import numpy as np

from ._frames import KEY_BYTES, BadFrame, Channel, Progress, pack_argument, read_exactly, unpack_argument
from ._rows import describe, numeric, run_rows
from ._tree import TOKEN_ENV, kill_tree

#: consecutive per-call hangs after which the rest of a call is not tried
HANGS_PER_CALL = 3


class Hang(BaseException):  # noqa: N818 - a BaseException, so a target's `except Exception` lets it through
    """Raised inside a target call that ran past its time."""


class _Worker:
    def __init__(self, progress: Progress):
        self.progress = progress
        self.targets: dict[str | None, Any] = {}
        self.timeout = 0.0
        signal.signal(signal.SIGALRM, self._expire)

    def _expire(self, signum: int, frame: Any) -> None:
        raise Hang(f"did not return within {self.timeout:.3g} s (hang)")

    @contextlib.contextmanager
    def guard(self, first: int, count: int, timeout: float) -> Iterator[None]:
        self.progress.set(first, count)
        self.timeout = timeout
        if math.isfinite(timeout):  # inf: no limit (setitimer refuses inf)
            signal.setitimer(signal.ITIMER_REAL, timeout)
        try:
            yield
        finally:
            signal.setitimer(signal.ITIMER_REAL, 0)

    def target(self, seq: str | None) -> Any:
        if seq not in self.targets:
            self.targets[seq] = self.targets[None].for_seq(seq)
        return self.targets[seq]

    def call(self, req: dict[str, Any]) -> tuple[Any, ...]:
        t = self.target(req["seq"])
        fn = t.function(req["which"])
        inputs: np.ndarray = req["inputs"]
        tail: tuple[int, ...] = req["tail"]
        values = np.full((inputs.shape[0], *tail), np.nan)
        errors: list[str | None] = [None] * inputs.shape[0]
        hangs = 0
        never_answered = not req["answered_before"]
        gave_up: list[str] = []

        def on_error(i: int, text: str, exc: BaseException) -> None:
            nonlocal hangs
            errors[i] = str(exc) if isinstance(exc, _NotRun | Hang) else text
            if isinstance(exc, Hang):
                hangs += 1

        def guarded(first: int, count: int) -> contextlib.AbstractContextManager[None]:
            if gave_up:
                raise _NotRun(gave_up[0])
            if hangs >= HANGS_PER_CALL or (never_answered and hangs + req["hangs_before"] >= 2):
                gave_up.append(f"not run: the target hung on {hangs + req['hangs_before']} calls before this one "
                               "and has not answered any")
                raise _NotRun(gave_up[0])
            return self.guard(first, count, req["timeout"] + req["per_row"] * count)

        run_rows(fn, inputs, tail, batched=t.batched, values=values, on_error=on_error, guard=guarded,
                 whole_first=req["whole_first"], catch=BaseException)
        self.progress.set(inputs.shape[0], 0)
        answered = req["answered_before"] or any(e is None for e in errors)
        # most rows answer: send only the others
        failed = [] if errors.count(None) == len(errors) else [i for i, e in enumerate(errors) if e is not None]
        return ("done", values, failed, [errors[i] for i in failed], hangs, answered)

    def raw(self, req: dict[str, Any]) -> tuple[Any, ...]:
        t = self.target(req["seq"])
        fn = t.function(req["which"])
        arg = unpack_argument(req["arg"])
        keep = copy.deepcopy(arg)
        try:
            with self.guard(0, 1, req["timeout"]):
                out = fn(arg)
            value = numeric(out, cast=False)
        except BaseException as exc:  # noqa: BLE001 - everything the target does is a finding
            reply: tuple[Any, ...] = ("raw-error", isinstance(exc, ValueError) and not isinstance(exc, Hang),
                                      str(exc) if isinstance(exc, Hang) else describe(exc), isinstance(exc, Hang))
        else:
            reply = ("raw", value)
        changed = not _same(arg, keep)
        return (*reply, pack_argument(arg) if changed else None)


class _NotRun(Exception):
    pass


def _same(a: Any, b: Any) -> bool:
    try:
        return bool(np.array_equal(np.asarray(a), np.asarray(b), equal_nan=True))
    except Exception:  # noqa: BLE001 - not comparable as arrays
        return bool(a == b)


def _become_subreaper() -> None:
    """Orphans among the target's processes are re-parented to this process, not to init (Linux
    PR_SET_CHILD_SUBREAPER), so they stay in the tree the parent kills."""
    if sys.platform.startswith("linux"):
        with contextlib.suppress(OSError, AttributeError):
            ctypes.CDLL(None, use_errno=True).prctl(36, 1, 0, 0, 0)  # PR_SET_CHILD_SUBREAPER


def _send(channel: Channel, progress: Progress | None, reply: tuple[Any, ...]) -> None:
    try:
        channel.send(reply)
    except ValueError as exc:  # e.g. the target put an object into a list argument it was given
        channel.send(("error", f"the worker cannot send the answer back: {exc}"))
    if progress is not None:
        progress.mark_sent()


def main() -> None:
    _become_subreaper()
    in_fd, out_fd = os.dup(0), os.dup(1)
    null = os.open(os.devnull, os.O_RDWR)
    os.dup2(null, 0)
    os.dup2(null, 1)
    sys.stdin = open(os.devnull)  # noqa: SIM115 - lives as long as the process
    sys.stdout = open(os.devnull, "w")  # noqa: SIM115
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        channel = Channel(read_exactly(in_fd, KEY_BYTES), in_fd, out_fd, parent=False)
        _serve(channel)
    except BadFrame as exc:
        sys.stderr.write(f"eulerlab worker: bad frame from eulerlab ({exc})\n")
        sys.stderr.flush()
        os._exit(3)
    except (EOFError, BrokenPipeError):
        pass  # eulerlab is gone or closed the channel
    finally:  # the target's processes do not outlive it
        kill_tree(os.getpid(), token=os.environ.get(TOKEN_ENV), spare_root=True)


def _serve(channel: Channel) -> None:
    init = channel.recv()
    sys.path[:] = init["sys_path"]
    from ._load import describe_target, load_target

    progress = Progress(init["progress_fd"])
    os.close(init["progress_fd"])  # the mapping stays; the target has one descriptor less to find
    worker = _Worker(progress)
    try:
        with worker.guard(0, 1, init["timeout"]):
            worker.targets[None] = load_target(init["spec"], seq=init["seq"], isolate=False,
                                                   **init["library"])
        ready: tuple[Any, ...] = ("ready", describe_target(worker.targets[None]))
    except BaseException as exc:  # noqa: BLE001 - a failed import is the user's error, reported by the parent
        text = str(exc) if type(exc).__name__ == "TargetError" else f"importing it failed: {describe(exc)}"
        _send(channel, worker.progress, ("error", text))
        return
    _send(channel, worker.progress, ready)
    while True:
        req = channel.recv()
        try:
            if req["op"] == "describe":
                reply: tuple[Any, ...] = ("info", describe_target(worker.target(req["seq"])))
            elif req["op"] == "call":
                reply = worker.call(req)
            else:
                reply = worker.raw(req)
        except BaseException as exc:  # noqa: BLE001 - e.g. for_seq refused the sequence
            reply = ("error", str(exc) if isinstance(exc, ValueError) else describe(exc))
        _send(channel, worker.progress, reply)


if __name__ == "__main__":
    main()
