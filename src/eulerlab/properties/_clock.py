"""The time a check may take, and what it cut short when that ran out.

A check's budget is the time of its runs of the catalogue (one per convention, one more per
reading it re-runs under): each run may take the ``budget`` (seconds per convention; for a slow
scalar target the time its least sweep of ``min_samples`` samples costs, at most
:data:`MIN_SWEEP_ROOM` seconds more) plus :data:`TIMEOUT_ROOM` calls that run to their timeout.
A check ends within twice its budget plus :data:`STARTUP_ROOM` seconds (the catalogue's fixed
inputs, its shrinking and starting the target's processes again take time whatever the budget),
measured from when the target is loaded: :class:`RunClock` sets the deadline
(:func:`eulerlab.targets.using_deadline`) under which every call of an isolated target, a
``lib:`` library, an ``exec:`` program or an adapter's program runs. A call the deadline cuts
short, and every property after it, is ``not-run`` with the reason, never a pass; the report
lists what was cut short (:attr:`~eulerlab.properties.CheckReport.cut_short`).

``budget`` or ``timeout`` ``math.inf`` (no limit) sets no deadline.
"""

from __future__ import annotations

import math
import time
from collections.abc import Iterator
from contextlib import contextmanager

from ..targets import ProcessAdapter, RunDeadline, Target, using_deadline

__all__ = ["MIN_SWEEP_ROOM", "STARTUP_ROOM", "TIMEOUT_ROOM", "RunClock", "target_timeout"]

#: calls of one run of the catalogue that may run to their timeout within its time (one call's
#: death budget: a call starts a dead target's process again at most 3 times)
TIMEOUT_ROOM = 3
#: seconds a check may take beyond twice its budget: the catalogue's fixed part and restarts
STARTUP_ROOM = 10.0
#: the most seconds a scalar target's least sweep (``min_samples``) adds to a run's budget
MIN_SWEEP_ROOM = 10.0
#: the per-call timeout assumed for a target that sets none (an in-process object)
DEFAULT_TIMEOUT = 5.0


def target_timeout(target: Target, timeout: float | None) -> float:
    """The seconds one call of ``target`` may take: ``timeout`` if given, else the target's own
    (its worker's, its adapter program's), else :data:`DEFAULT_TIMEOUT`."""
    if timeout is not None:
        return timeout
    if target.worker is not None:
        return target.worker.timeout
    if isinstance(target.obj, ProcessAdapter):
        return target.obj.timeout
    return DEFAULT_TIMEOUT


class RunClock:
    """The deadline of one check: it grows by twice each run's budget as the run begins.

    Args:
        budget: seconds per run of the catalogue (``CheckOptions.budget``).
        timeout: seconds one call may take.
    """

    def __init__(self, budget: float, timeout: float):
        self.budget, self.timeout = budget, timeout
        self.start = time.monotonic()
        self.runs = 0
        self._seconds = STARTUP_ROOM  # the check's allowance so far: its deadline is start + this
        self.limited = math.isfinite(budget) and math.isfinite(timeout)
        self.cut: list[str] = []

    def begin_run(self) -> None:
        """A run of the catalogue begins: twice its budget is added to the check's time."""
        self.runs += 1
        self._seconds += 2 * (self.budget + TIMEOUT_ROOM * self.timeout)

    def widen(self, seconds: float) -> None:
        """The run's budget is ``seconds`` (at most :data:`MIN_SWEEP_ROOM`) more than ``budget``:
        a scalar target whose least sweep costs more than the budget."""
        self._seconds += 2 * min(max(seconds, 0.0), MIN_SWEEP_ROOM)

    @property
    def seconds(self) -> float:
        """The check's time: its deadline is this long after it began."""
        return self._seconds

    def deadline(self) -> RunDeadline | None:
        """The check's deadline now (None: no limit)."""
        if not self.limited:
            return None
        return RunDeadline(at=self.start + self._seconds, reason=self.reason())

    def reason(self) -> str:
        """Why a row was not run once the deadline passed."""
        return (f"the check ran out of time: it had {self._seconds:.3g} s (twice its budget of {self.runs} run(s) "
                f"of the catalogue x (budget {self.budget:g} s + {TIMEOUT_ROOM} x timeout {self.timeout:g} s), "
                f"plus {STARTUP_ROOM:g} s)")

    @property
    def passed(self) -> bool:
        """True once the deadline has passed."""
        deadline = self.deadline()
        return deadline is not None and deadline.passed

    def text(self) -> str:
        """``"not run: <reason>"``."""
        return f"not run: {self.reason()}"

    @contextmanager
    def active(self) -> Iterator[None]:
        """Calls of the target inside keep to the check's deadline."""
        with using_deadline(self.deadline()):
            yield

    def note_cut(self, what: str) -> None:
        """Record that ``what`` was cut short by the deadline (once per ``what``)."""
        line = f"{what}: {self.reason()}"
        if line not in self.cut:
            self.cut.append(line)
