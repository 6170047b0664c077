"""The worker process that runs one Python implementation under test, isolated from eulerlab.

Started by :mod:`eulerlab.properties.worker` as ``python -m eulerlab.properties._worker_main``.
The protocol runs over file descriptors duplicated from stdin/stdout at start; fd 0 and 1 then
point at /dev/null, so whatever the target prints or reads cannot corrupt it. Each call of the
target is guarded by an interval timer: a call that does not return in time raises
:class:`Hang` inside it (a target stuck in C code, or one that swallows the exception, is killed
by the parent instead). Everything the target raises, ``SystemExit`` and ``KeyboardInterrupt``
included, is a finding about the row that caused it; SIGINT is ignored (Ctrl-C is the parent's).
"""

from __future__ import annotations

import contextlib
import copy
import os
import signal
import sys
from collections.abc import Iterator
from typing import Any

import numpy as np

from ._frames import Progress, pack_argument, read_frame, unpack_argument, write_frame
from ._rows import describe, numeric, run_rows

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
        fn = t.compose_fn if req["which"] == "compose" else t.decompose_fn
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
        return ("done", values, errors, hangs, answered)

    def raw(self, req: dict[str, Any]) -> tuple[Any, ...]:
        t = self.target(req["seq"])
        fn = t.compose_fn if req["which"] == "compose" else t.decompose_fn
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


def main() -> None:
    proto_in = os.fdopen(os.dup(0), "rb", buffering=0)
    proto_out = os.fdopen(os.dup(1), "wb", buffering=0)
    null = os.open(os.devnull, os.O_RDWR)
    os.dup2(null, 0)
    os.dup2(null, 1)
    sys.stdin = open(os.devnull)  # noqa: SIM115 - lives as long as the process
    sys.stdout = open(os.devnull, "w")  # noqa: SIM115
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    init = read_frame(proto_in)
    sys.path[:] = init["sys_path"]
    from .target import describe_target, load_target

    worker = _Worker(Progress(init["progress"]))
    try:
        with worker.guard(0, 1, init["timeout"]):
            worker.targets[None] = load_target(init["spec"], seq=init["seq"], isolate=False,
                                                   **init["library"])
        write_frame(proto_out, ("ready", describe_target(worker.targets[None])))
    except BaseException as exc:  # noqa: BLE001 - a failed import is the user's error, reported by the parent
        text = str(exc) if type(exc).__name__ == "TargetError" else f"importing it failed: {describe(exc)}"
        write_frame(proto_out, ("error", text))
        return
    while True:
        try:
            req = read_frame(proto_in)
        except EOFError:
            return
        try:
            if req["op"] == "describe":
                reply: tuple[Any, ...] = ("info", describe_target(worker.target(req["seq"])))
            elif req["op"] == "call":
                reply = worker.call(req)
            else:
                reply = worker.raw(req)
        except BaseException as exc:  # noqa: BLE001 - e.g. for_seq refused the sequence
            reply = ("error", str(exc) if isinstance(exc, ValueError) else describe(exc))
        write_frame(proto_out, reply)


if __name__ == "__main__":
    main()
