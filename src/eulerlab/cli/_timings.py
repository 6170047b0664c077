"""Where a command's time went (``eulerlab fit --profile``): wall seconds per phase, and the time
since the process started (interpreter start and imports are the rest).

Named for what it holds, :class:`Timings`, so that "profile" keeps its other meanings apart: the
lock profile (:func:`eulerlab.properties.lock_profile`), Hypothesis settings profiles
(``HYPOTHESIS_PROFILE``) and the attitude profile matrix of vector fits.
"""

from __future__ import annotations

import contextlib
import os
import time
from collections.abc import Iterator

__all__ = ["Timings", "process_age"]


def process_age() -> float | None:
    """Seconds since this process started (Linux ``/proc``), None where that cannot be read."""
    try:
        with open("/proc/self/stat", encoding="ascii") as f:
            start_ticks = int(f.read().rpartition(")")[2].split()[19])  # field 22: starttime
        with open("/proc/uptime", encoding="ascii") as f:
            uptime = float(f.read().split()[0])
        return uptime - start_ticks / os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, IndexError):
        return None


class Timings:
    """Accumulates wall seconds per named phase; :meth:`line` says how they add up. A phase that
    ran partly in a background thread (``eulerlab fit`` reads the next block beside the fit) counts
    only the time the command waited for it; :meth:`beside` adds the thread's own time to its entry."""

    def __init__(self) -> None:
        self.began = time.perf_counter()
        self.age_at_start = process_age()
        self.seconds: dict[str, float] = {}
        self.background: dict[str, float] = {}

    @contextlib.contextmanager
    def phase(self, name: str) -> Iterator[None]:
        """Time the block as (part of) phase ``name``."""
        t0 = time.perf_counter()
        try:
            yield
        finally:
            self.seconds[name] = self.seconds.get(name, 0.0) + time.perf_counter() - t0

    def beside(self, name: str, seconds: float) -> None:
        """Record that phase ``name`` also ran for ``seconds`` in a background thread, beside the
        other phases (so they overlap: these seconds are not part of the total)."""
        self.background[name] = self.background.get(name, 0.0) + seconds

    def line(self) -> str:
        """``profile: start and import 0.31 s, read 0.02 s waited (0.40 s in a thread beside the
        rest), fit 0.01 s, ... (total 0.90 s)`` (the word ``profile`` is the ``--profile`` option's)."""
        parts = []
        total = time.perf_counter() - self.began
        if self.age_at_start is not None:
            parts.append(f"start and import {self.age_at_start:.2f} s")
            total += self.age_at_start
        counted = sum(self.seconds.values())
        for name, sec in self.seconds.items():
            beside = self.background.get(name)
            extra = "" if beside is None else f" waited ({beside:.2f} s in a thread beside the rest)"
            parts.append(f"{name} {sec:.2f} s{extra}")
        parts.append(f"other {max(0.0, time.perf_counter() - self.began - counted):.2f} s")
        return f"profile: {', '.join(parts)} (total {total:.2f} s)"
