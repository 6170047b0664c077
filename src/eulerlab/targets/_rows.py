"""Calling an implementation on a batch, row by row where it must: one home for the rules, used
in-process and inside the isolated worker.

A batched implementation is called once on the whole batch; if that raises (anything but
:class:`~eulerlab.errors.RowErrors`, which carries the per-row answers) or returns something
that is not ``n`` rows of numbers, it is called again one row at a time, so a failure on one row
never costs the others. A scalar implementation is called once per row. Every answer must be
numbers of the expected shape: strings, None, objects or the wrong shape are that row's failure.
A call that was not run (:class:`~eulerlab.targets._limits.NotRun`: the run's deadline passed, or
the call's death budget is spent) leaves that row and every later one not run, untried.
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Callable, Iterator
from contextlib import AbstractContextManager
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import ProtocolError, RowErrors, TargetFailure, TargetValueError
from ._limits import NotRun
from ._supervisor import Terminated

__all__ = ["describe", "numeric", "run_rows"]

#: ``guard(first_row, n_rows)``: a context around each call of the implementation (the worker
#: marks progress and arms its timeout there).
Guard = Callable[[int, int], AbstractContextManager[None]]
OnError = Callable[[int, str, BaseException], None]


@contextlib.contextmanager
def _no_guard(first: int, count: int) -> Iterator[None]:
    yield


def describe(exc: BaseException) -> str:
    """``Type: message (file:line)`` of an exception raised by the implementation (an isolated
    one's exceptions arrive described already)."""
    if isinstance(exc, TargetFailure | TargetValueError | ProtocolError):
        return str(exc)
    tb = exc.__traceback__
    while tb is not None and tb.tb_next is not None:  # to the frame that raised, reading no source line
        tb = tb.tb_next  # (traceback.extract_tb reads every frame's: 64 of the 66 us a raising row cost)
    where = f" ({Path(tb.tb_frame.f_code.co_filename).name}:{tb.tb_lineno})" if tb is not None else ""
    text = str(exc)
    return f"{type(exc).__name__}: {text}{where}" if text else f"{type(exc).__name__}{where}"


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


def numeric(value: Any, shape: tuple[int, ...] | None = None, *, cast: bool = True) -> np.ndarray:
    """``value`` as a float array (of ``shape``, if given; in its own dtype if not ``cast``), or
    ValueError saying what came back. Booleans, integers and floats count as numbers; strings,
    None, objects and complex numbers do not."""
    try:
        arr = np.asarray(value)
    except Exception as exc:  # noqa: BLE001 - ragged nests and exotic objects
        raise ValueError(f"returned {_short(value)}, which is not an array of numbers ({exc})") from None
    if arr.dtype.kind not in "biuf":
        raise ValueError(f"returned {_short(value)} (dtype {arr.dtype}), expected an array of real numbers")
    if shape is not None:
        if arr.size != math.prod(shape):  # not np.prod: 4 of the 5 us this takes a row
            raise ValueError(f"returned shape {arr.shape}, expected {shape}")
        arr = arr.reshape(shape)
    return arr.astype(float, copy=False) if cast else arr


def run_rows(fn: Callable[[Any], Any], inputs: np.ndarray, tail: tuple[int, ...], *, batched: bool,
             values: np.ndarray, on_error: OnError, guard: Guard = _no_guard, whole_first: bool = True,
             catch: type[BaseException] | tuple[type[BaseException], ...] = Exception) -> None:
    """Fill ``values`` (n, *tail), NaN beforehand, with ``fn``'s answers for the n ``inputs``;
    report each row that fails through ``on_error(row, text, exception)``.

    ``whole_first`` (batched implementations): try the whole batch in one call before going row
    by row. ``catch``: what counts as the implementation's failure (the worker catches every
    BaseException: a ``sys.exit`` or ``KeyboardInterrupt`` of the target is a finding there).
    """
    n = inputs.shape[0]

    def not_run(first: int, exc: NotRun) -> None:
        for i in range(first, n):
            on_error(i, str(exc), exc)

    if batched and whole_first and n:
        try:
            with guard(0, n):
                out = fn(inputs.copy())
            values[...] = numeric(out, (n, *tail))
            return
        except RowErrors as partial:
            try:
                if len(partial.errors) != n:
                    raise ValueError(f"{len(partial.errors)} row errors for {n} rows")
                values[...] = numeric(partial.values, (n, *tail))
            except ValueError as exc:
                for i in range(n):
                    on_error(i, f"RowErrors with unusable values: {exc}", exc)
                return
            for i, text in enumerate(partial.errors):
                if text is not None:
                    values[i] = np.nan
                    on_error(i, str(text), partial)
            return
        except NotRun as exc:
            not_run(0, exc)
            return
        except Terminated:  # eulerlab's SIGTERM (a SystemExit), never the target's
            raise
        except catch:  # isolate the bad rows one by one below
            pass
    for i in range(n):
        try:
            with guard(i, 1):
                arg = inputs[i : i + 1].copy() if batched else inputs[i].copy()
                out = fn(arg)
            values[i] = numeric(out, tail)
        except NotRun as exc:
            not_run(i, exc)
            return
        except Terminated:
            raise
        except catch as exc:
            on_error(i, describe(exc), exc)
