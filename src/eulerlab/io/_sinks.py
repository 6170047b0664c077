"""The one data path of ``eulerlab fit``, ``identify`` and ``posterior``: sources of row blocks and
sinks of per-row results.

A source (:class:`Source`) is a file read in blocks of consecutive rows (:class:`Block`):
:class:`~._readers.MatrixReader` (CSV, JSON, ``.npy``; also read whole with ``read()`` or for one
row with ``row(i)``), the blocks of ``VectorFile.chunks`` (vector observations), and the Zarr /
Parquet stores as dask arrays (:mod:`._stores`, fitted lazily chunk by chunk). A sink (:class:`Sink`)
takes the fitted rows of each block in order: :class:`JsonRows` (``--json``, streamed) and
:class:`~._stores.ResultWriter` (``--out``, Zarr or Parquet). The results themselves say how they
are written (:class:`Rows`: ``json_text`` and ``columns``, e.g. ``eulerlab.fitting.FitResult``), so
this package never needs to know the fit.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import IO, Any, Protocol

import numpy as np
from numpy.typing import NDArray

from ._output import atomic_path

__all__ = ["Block", "JsonRows", "Rows", "Sink", "Source"]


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

    def __iter__(self) -> Iterator[Any]: ...

    def describe(self) -> str:
        """What was read (after iterating): the file, its rows and what was skipped."""
        ...


class Rows(Protocol):
    """Per-row results of one block, as a sink takes them (``eulerlab.fitting.FitResult``)."""

    def columns(self, timestamps: NDArray[np.float64] | None = None) -> Mapping[str, NDArray[np.generic]]:
        """The results as named columns, one entry per row (what Zarr / Parquet sinks store)."""
        ...

    def json_text(self, start: int = 0, *, lines: NDArray[np.int64] | None = None,
                  timestamps: NDArray[np.float64] | None = None, scale: float = 1.0) -> str:
        """The rows as strict-JSON objects joined by ``",\\n"``, numbered from ``start``."""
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
    list), the rows of every block (:meth:`Rows.json_text`, joined by ``",\\n"``) and the ``tail``
    given to :meth:`close`, streamed to a temporary file renamed onto ``path`` when complete
    (:func:`~._output.atomic_path`). Angles and standard errors are multiplied by ``scale``."""

    def __init__(self, path: str | Path, head: str, *, scale: float = 1.0):
        self._stack = contextlib.ExitStack()
        tmp = self._stack.enter_context(atomic_path(path))
        self._out: IO[str] = self._stack.enter_context(open(tmp, "w", encoding="utf-8"))
        self._out.write(head)
        self.scale = scale
        self._first = True

    def write(self, rows: Rows, block: Block) -> None:
        """Append the rows of ``block`` to the document."""
        text = rows.json_text(block.start, lines=block.lines, timestamps=block.timestamps, scale=self.scale)
        if text:
            self._out.write(text if self._first else ",\n" + text)
            self._first = False

    def close(self, tail: str = "") -> None:
        """Write ``tail`` and move the document into place."""
        self._out.write(tail)
        self._stack.close()

    def abort(self) -> None:
        """Remove the temporary document (after an error)."""
        with contextlib.suppress(RuntimeError):
            self._stack.__exit__(RuntimeError, RuntimeError("aborted"), None)
