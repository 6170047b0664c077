"""What keeps a run finite, for every transport alike: the run's deadline, each call's end, and
the death budget of a supervised child process.

* The run's deadline (:func:`run_deadline`, set by a check from its budget) is the time by which
  every call of an implementation in another process (the worker of a Python or ``lib:`` target,
  an ``exec:`` program or a built-in adapter's program) has ended. A call of ``timeout`` seconds
  ends at :func:`call_end`: its own limit, or the run's deadline where that comes first. A call
  asked for once the deadline has passed is not made, and one the deadline cuts short is stopped
  (its process killed); both are *not run* (:class:`NotRun`, a text starting ``"not run: "``),
  never a hang or a crash of the target: the time ran out for the run, not for the target.
* The death budget (:class:`DeathBudget`): a supervised child that dies (a crash, a hang it did
  not survive, garbage on its channel) is started again for the next request, but at most
  ``per_call`` times in one call; the rest of that call is not run. Once it died ``strict_after``
  times in all, one death ends a call.

The deadline is held in a :class:`contextvars.ContextVar`: each thread (and each task of an
asyncio loop) has its own, so runs in parallel threads keep their own deadlines.
"""

from __future__ import annotations

import contextlib
import math
import time
from collections.abc import Iterator
from contextvars import ContextVar
from dataclasses import dataclass

from ..errors import ProtocolError

__all__ = ["NOT_RUN", "DeathBudget", "NotRun", "RunDeadline", "call_end", "current_deadline", "run_deadline",
           "using_deadline"]

#: the start of the text of every call, or row, that was not run
NOT_RUN = "not run:"


class NotRun(ProtocolError):
    """A call that was not run, or was stopped before it answered, for a reason of the run's (its
    deadline passed, or the call's death budget is spent); the text starts with :data:`NOT_RUN`."""


@dataclass(frozen=True, kw_only=True)
class RunDeadline:
    """The end of a run.

    Attributes:
        at: the :func:`time.monotonic` time by which every call has ended.
        reason: why nothing runs after it, for reports ("the check's time budget of 8 s ran out").
    """

    at: float
    reason: str

    def left(self) -> float:
        """Seconds until the deadline (negative once passed)."""
        return self.at - time.monotonic()

    @property
    def passed(self) -> bool:
        """True once the deadline has passed."""
        return time.monotonic() >= self.at

    def text(self) -> str:
        """``"not run: <reason>"``: what a call or row the deadline left unrun says."""
        return f"{NOT_RUN} {self.reason}"

    def refuse(self) -> None:
        """Raise :class:`NotRun` if the deadline has passed (before a call is made)."""
        if self.passed:
            raise NotRun(self.text())


_CURRENT: ContextVar[RunDeadline | None] = ContextVar("eulerlab_run_deadline", default=None)


def current_deadline() -> RunDeadline | None:
    """The deadline of the run in progress (in this thread), or None: no limit."""
    return _CURRENT.get()


@contextlib.contextmanager
def run_deadline(seconds: float, reason: str) -> Iterator[RunDeadline | None]:
    """While active, every supervised call ends within ``seconds`` from now (``math.inf``: no
    limit; an outer deadline that comes first stays). Yields the deadline in force (None: none).

    Raises:
        ValueError: ``seconds`` is not a number > 0.
    """
    if not (isinstance(seconds, int | float) and seconds > 0):
        raise ValueError(f"a run's deadline must be a number of seconds > 0 (math.inf: none), got {seconds!r}")
    outer = _CURRENT.get()
    deadline = outer
    if math.isfinite(seconds):
        at = time.monotonic() + float(seconds)
        if outer is None or at < outer.at:
            deadline = RunDeadline(at=at, reason=reason)
    token = _CURRENT.set(deadline)
    try:
        yield deadline
    finally:
        _CURRENT.reset(token)


@contextlib.contextmanager
def using_deadline(deadline: RunDeadline | None) -> Iterator[None]:
    """While active, ``deadline`` is the run's (None: no limit), whatever was set outside."""
    token = _CURRENT.set(deadline)
    try:
        yield
    finally:
        _CURRENT.reset(token)


def call_end(timeout: float) -> tuple[float, RunDeadline | None]:
    """When a call of ``timeout`` seconds (``math.inf``: no limit) starting now must end, as a
    :func:`time.monotonic` time, and the run's deadline when that is what ends it (else None).

    Raises:
        NotRun: the run's deadline has passed: the call is not to be made.
    """
    end = time.monotonic() + timeout
    run = _CURRENT.get()
    if run is None:
        return end, None
    run.refuse()
    return (run.at, run) if run.at <= end else (end, None)


class DeathBudget:
    """How often a supervised child may die before a call stops starting it again.

    Args:
        per_call: deaths in one call after which the rest of that call is not run.
        strict_after: deaths in all after which one death ends a call.

    Raises:
        ValueError: a count below 1.
    """

    def __init__(self, per_call: int = 3, strict_after: int = 12):
        for name, value in (("per_call", per_call), ("strict_after", strict_after)):
            if not (isinstance(value, int) and value >= 1):
                raise ValueError(f"{name} must be a whole number >= 1, got {value!r}")
        self.per_call, self.strict_after = per_call, strict_after
        self.deaths = 0  #: deaths in all
        self._start: int | None = None  # deaths when the outermost open call began
        self._limit = per_call  # deaths the open call may have

    def limit(self) -> int:
        """Deaths the call now beginning may have: ``per_call``, or 1 once the child died
        ``strict_after`` times."""
        return self.per_call if self.deaths < self.strict_after else 1

    def died(self) -> None:
        """Count one death."""
        self.deaths += 1

    @contextlib.contextmanager
    def call(self) -> Iterator[None]:
        """One call (nested calls are parts of the outermost one): its deaths are counted apart."""
        if self._start is not None:
            yield
            return
        self._start, self._limit = self.deaths, self.limit()
        try:
            yield
        finally:
            self._start = None

    def in_call(self) -> int:
        """Deaths since the open call began (0 outside a call)."""
        return 0 if self._start is None else self.deaths - self._start

    def spent(self) -> bool:
        """True when the open call has had as many deaths as it may (never outside a call)."""
        return self._start is not None and self.in_call() >= self._limit
