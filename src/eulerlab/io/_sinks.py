"""The one data path of ``eulerlab fit``, ``identify`` and ``posterior``: sources of row blocks and
sinks of per-row results.

A source (:class:`Source`) is a file read in blocks of consecutive rows (:class:`Block`; the
concrete blocks share :class:`~._readers.RowBlock`): :class:`~._readers.MatrixReader` (CSV, JSON,
``.npy``; also read whole with ``read()`` or for one row with ``row(i)``),
:class:`~._readers.VectorFile` (vector observations, read whole) and, in ``eulerlab fit``, the Zarr /
Parquet stores as dask arrays (:mod:`._stores`, fitted lazily chunk by chunk). :class:`Prefetch`
reads a source's next block in a background thread while the caller fits the current one. A sink
(:class:`Sink`) takes the fitted rows of each block in order: :class:`JsonRows` (``--json``,
streamed) and :class:`~._stores.ResultWriter` (``--out``, Zarr or Parquet). The results themselves
say how they are written (:class:`Rows`: ``json_bytes`` and ``columns``, e.g.
``eulerlab.fitting.FitResult``), so this package never needs to know the fit.
"""

from __future__ import annotations

import contextlib
import time
from collections import deque
from collections.abc import Iterable, Iterator, Mapping
from concurrent.futures import Future, ThreadPoolExecutor
from pathlib import Path
from types import TracebackType
from typing import IO, Generic, Protocol, TypeVar

import numpy as np
from numpy.typing import NDArray

from ._output import atomic_path

__all__ = ["Block", "JsonRows", "Prefetch", "Rows", "Sink", "Source"]


class Block(Protocol):
    """A block of consecutive rows of a source: where it starts (0-based row), how many rows, the
    CSV line of each row (or None), the timestamps (or None), and the progress (``done`` of
    ``total``, in the source's own unit: bytes or rows)."""

    @property
    def start(self) -> int:
        """The 0-based row of the block's first row in the source."""
        ...

    @property
    def size(self) -> int:
        """How many rows the block holds."""
        ...

    @property
    def lines(self) -> NDArray[np.int64] | None:
        """(size,) the CSV line of each row, or None for sources without lines."""
        ...

    @property
    def timestamps(self) -> NDArray[np.float64] | None:
        """(size,) the timestamp of each row, or None when the source has none."""
        ...

    @property
    def done(self) -> int:
        """Progress after this block, in the source's unit (bytes or rows)."""
        ...

    @property
    def total(self) -> int:
        """The whole source in the unit of :attr:`done`."""
        ...


class Source(Protocol):
    """Rows read block by block, in order; ``describe()`` says what was read (after iterating)."""

    def __iter__(self) -> Iterator[Block]:
        """The blocks, in row order (a source whose data is bad raises ValueError while iterating)."""
        ...

    def describe(self) -> str:
        """What was read (after iterating): the file, its rows and what was skipped."""
        ...

    def row_count(self) -> int | None:
        """The number of rows of the whole source once its first block is read, or None where it is
        known only at the end (CSV, JSON)."""
        ...


class Rows(Protocol):
    """Per-row results of one block, as a sink takes them (``eulerlab.fitting.FitResult``)."""

    def columns(self, timestamps: NDArray[np.float64] | None = None) -> Mapping[str, NDArray[np.generic]]:
        """The results as named columns, one entry per row (what Zarr / Parquet sinks store)."""
        ...

    def json_bytes(self, start: int = 0, *, lines: NDArray[np.int64] | None = None,
                   timestamps: NDArray[np.float64] | None = None, scale: float = 1.0) -> bytes:
        """The rows as strict-JSON objects (UTF-8) joined by ``b",\\n"``, numbered from ``start``."""
        ...


class Sink(Protocol):
    """Where the results of each block go, in row order; nothing is in place before :meth:`close`,
    and :meth:`abort` removes what was written so far."""

    def write(self, rows: Rows, block: Block) -> None:
        """Take the results of one block (blocks come in row order)."""
        ...

    def close(self) -> None:
        """Put the complete output in place."""
        ...

    def abort(self) -> None:
        """Remove what was written so far (after an error)."""
        ...


class JsonRows:
    """``--json``: one JSON document, ``head`` (the text up to and with the opening of the rows
    list), the rows of every block (:meth:`Rows.json_bytes`, joined by ``",\\n"``) and the ``tail``
    given to :meth:`close`, streamed as bytes (UTF-8) to a temporary file renamed onto ``path`` when
    complete (:func:`~._output.atomic_path`). Angles and standard errors are multiplied by ``scale``."""

    def __init__(self, path: str | Path, head: str, *, scale: float = 1.0):
        self._stack = contextlib.ExitStack()
        tmp = self._stack.enter_context(atomic_path(path))
        self._out: IO[bytes] = self._stack.enter_context(open(tmp, "wb"))
        self._out.write(head.encode())
        self.scale = scale
        self._first = True

    def write(self, rows: Rows, block: Block) -> None:
        """Append the rows of ``block`` to the document."""
        data = rows.json_bytes(block.start, lines=block.lines, timestamps=block.timestamps, scale=self.scale)
        if data:
            if not self._first:
                self._out.write(b",\n")
            self._out.write(data)
            self._first = False

    def close(self, tail: str = "") -> None:
        """Write ``tail`` and move the document into place."""
        self._out.write(tail.encode())
        self._stack.close()

    def abort(self) -> None:
        """Remove the temporary document (after an error)."""
        with contextlib.suppress(RuntimeError):
            self._stack.__exit__(RuntimeError, RuntimeError("aborted"), None)


T = TypeVar("T")
_END = object()  # what the reading thread returns at the end of the source


class Prefetch(Generic[T]):
    """The items of ``source`` in order, each one made in a background thread (a one-thread
    :class:`~concurrent.futures.ThreadPoolExecutor`) while the caller works on the one before: a
    source that releases the GIL while it parses (pyarrow's CSV parser, file reads) is read beside the
    fit. At most ``depth`` items are asked for ahead, so memory stays bounded (by ``depth + 1`` items:
    those made or being made, and the one the caller holds).

    An exception of the source reaches the caller from :meth:`__next__` after the items before it,
    as the same exception object, and ends the iteration. :meth:`close` (also on leaving a ``with``
    block) waits for the item being made, stops the thread and closes the source's iterator (a file
    it holds is closed). ``seconds``: the time the thread spent in the source so far.
    """

    def __init__(self, source: Iterable[T], *, depth: int = 1):
        if depth < 1:
            raise ValueError(f"depth must be a positive number of items, got {depth!r}")
        self.seconds = 0.0
        self._it = iter(source)
        self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="eulerlab-prefetch")
        self._ahead: deque[Future[object]] = deque(self._pool.submit(self._make) for _ in range(depth))

    def _make(self) -> object:
        t0 = time.perf_counter()
        try:
            return next(self._it, _END)
        finally:
            self.seconds += time.perf_counter() - t0

    def __iter__(self) -> Prefetch[T]:
        return self

    def __next__(self) -> T:
        if not self._ahead:
            raise StopIteration
        try:
            item = self._ahead.popleft().result()
        except BaseException:
            self.close()
            raise
        if item is _END:
            self.close()
            raise StopIteration
        self._ahead.append(self._pool.submit(self._make))
        return item  # type: ignore[return-value]  # an item of the source

    def close(self) -> None:
        """Wait for the item being made, stop the thread and close the source's iterator."""
        for future in self._ahead:
            future.cancel()
        self._ahead.clear()
        self._pool.shutdown(wait=True)
        close = getattr(self._it, "close", None)
        if close is not None:
            close()

    def __enter__(self) -> Prefetch[T]:
        return self

    def __exit__(self, kind: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None) -> None:
        self.close()
