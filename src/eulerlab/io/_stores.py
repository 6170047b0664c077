"""Out-of-core files for ``eulerlab fit``: Zarr and Parquet (and ``.npy`` memory-mapped) read as dask
arrays, and the per-row results written back to Zarr or Parquet one chunk at a time (the ``dask``
extra: ``pip install 'eulerlab[dask]'``).

Inputs (never guessed):

* Zarr: an array of shape (n, 3, 3) or (n, 9), or a group holding ``matrices`` (and optionally
  ``timestamps`` (n,)); for ``--vectors`` a group holding ``body`` and ``reference`` (n, k, 3)
  (optionally ``timestamps``); for ``--quaternions`` an array (n, 4) or a group holding
  ``quaternions`` (optionally ``timestamps``). Read in the store's own chunks along the first
  axis.
* Parquet: 9 numeric columns (a row-major matrix), or 10 with the first named ``t``, ``time`` or
  ``timestamp``; for ``--vectors`` 6 k or 6 k + 1 columns as in CSV; for ``--quaternions`` 4 or 5.
  Read one row group per chunk, verifying page checksums where the writer stored them (a file
  without them can only be checked as far as its compression and encoding go: flipped bits in an
  uncompressed page read as numbers).
* ``.npy``: memory-mapped, in chunks of ``chunk`` rows.

Damaged inputs are refused with one ``ValueError`` naming the store, the array and the rows, never
read as data: a Zarr chunk missing from the store (its fill value would be fitted as measurements) is
found up front by comparing the store's chunk keys with the array's chunk grid; a chunk that does
not decode (a corrupt Zstd frame, a truncated file) or a Parquet row group that does not decode
fails when dask reads it. An array (or a Parquet file) of 0 rows is an error.

Outputs (``--out``): Zarr (a group of arrays: ``angles`` (n, k), ``stderr``, ``residual``, ``status``,
``locked``, ``converged`` and ``timestamps`` if read) or Parquet (one column per number: ``a1``..,
``stderr_a1``.., ``residual``, ``status``, ``locked``, ``converged``, ``t``), one row group per chunk,
written to a temporary name beside it and renamed when complete. Every store written carries the
mark :data:`RESULTS_MARK` (a Zarr attribute ``"eulerlab"``; Parquet schema metadata ``b"eulerlab"``),
and an output never replaces anything else (:func:`check_output`): not an input, nothing inside or
around an input, not a symbolic link, not a file or folder that lacks the mark (an empty folder may
be used).
"""

from __future__ import annotations

import json
import os
import shutil
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from .._extras import require

if TYPE_CHECKING:
    from .._typing import DaskArray

from ._sinks import Block, Rows

__all__ = ["LAZY_SUFFIXES", "OUT_SUFFIXES", "RESULTS_MARK", "ResultWriter", "check_output", "lazy_matrices",
           "lazy_quaternions", "lazy_vectors"]

#: what the stores are, in the message of a missing extra
STORES = "Zarr and Parquet files (and .npy with --scheduler)"

#: input files read as dask arrays
LAZY_SUFFIXES = (".zarr", ".parquet")
#: ``--out`` formats
OUT_SUFFIXES = (".zarr", ".parquet")
_TIME_NAMES = ("t", "time", "timestamp")
#: what marks a store as eulerlab's fit results (Zarr attribute / Parquet schema metadata ``eulerlab``);
#: only a store with this mark is ever replaced by ``--out``
RESULTS_MARK: dict[str, Any] = {"kind": "fit-results", "version": 1}


def _check_path(path: Path, what: str) -> None:
    if not path.exists():
        raise ValueError(f"no such file or store: {str(path)!r}; expected {what}")


def _zarr_group_or_array(path: Path) -> Any:
    import zarr

    try:
        return zarr.open(str(path), mode="r")
    except Exception as exc:  # noqa: BLE001 - zarr raises several types for a store it cannot read
        raise ValueError(f"{path}: not a Zarr array or group ({type(exc).__name__}: {exc})") from None


def _real(path: Path, name: str, x: Any, tail: tuple[int, ...]) -> Any:
    """A dask array (n, *tail) of real numbers from the store entry ``name``, as float64."""
    if x.dtype.kind not in "fiu":
        raise ValueError(f"{path}: {name!r} has dtype {x.dtype}; expected real numbers")
    if tuple(x.shape[1:]) != tail or x.ndim != 1 + len(tail):
        want = ", ".join(["n", *map(str, tail)])
        raise ValueError(f"{path}: {name!r} has shape {tuple(x.shape)}; expected ({want})")
    return x.astype(np.float64)


def _rows(start: int, stop: int) -> str:
    return f"row {start}" if stop - start == 1 else f"rows {start}-{stop - 1}"


class _ZarrBlocks:
    """A Zarr array as dask reads it (``shape``, ``dtype``, ``ndim``, ``__getitem__``), turning a
    chunk that does not decode into one ValueError naming the store, the array and the rows.
    Picklable (the path and the array's name; the array is opened again where it is read)."""

    def __init__(self, path: Path, component: str, array: Any):
        self.path, self.component = path, component  # the path as given (for messages)
        self.where = str(path.resolve())  # the path to open (a worker may run in another folder)
        self.shape: tuple[int, ...] = tuple(array.shape)
        self.dtype = array.dtype
        self.ndim = len(self.shape)
        self.rows_per_chunk = int((array.shards or array.chunks)[0]) if self.shape else 1
        self._array: Any = array

    def __getstate__(self) -> dict[str, Any]:
        return {**self.__dict__, "_array": None}

    def _open(self) -> Any:
        if self._array is None:
            import zarr

            node: Any = zarr.open(self.where, mode="r")
            self._array = node[self.component] if self.component else node
        return self._array

    def __getitem__(self, key: Any) -> np.ndarray:
        try:
            return np.asarray(self._open()[key])
        except Exception as exc:  # noqa: BLE001 - codecs and stores raise many types for a damaged chunk
            rows = key[0] if isinstance(key, tuple) and key and isinstance(key[0], slice) else slice(0, self.shape[0])
            start, stop, _ = rows.indices(self.shape[0])
            c = self.rows_per_chunk
            first, last = start // c, max(start, stop - 1) // c
            for i in range(first, last + 1):  # name the chunk that fails (dask may read several at once)
                try:
                    self._open()[i * c:min(stop, (i + 1) * c)]
                except Exception:  # noqa: BLE001 - as above
                    first, start, stop = i, max(start, i * c), min(stop, (i + 1) * c)
                    break
            what = str(exc).splitlines()[0][:200] if str(exc) else ""
            raise ValueError(f"{self.path}: array {_name(self.component)}: chunk {first} ({_rows(start, stop)}) "
                             f"cannot be read ({type(exc).__name__}: {what}); the store is damaged") from None


def _name(component: str) -> str:
    return repr(component) if component else "(the store's root array)"


def _missing_chunks(path: Path, component: str, array: Any) -> None:
    """Refuse an array with chunks missing from the store: zarr would read them as the fill value,
    and the fit would take the fill value for measurements. Counts with ``nchunks_initialized``;
    names the first missing chunk from the store's keys (local stores)."""
    try:
        complete = array.nchunks_initialized >= array.nchunks
    except Exception:  # noqa: BLE001 - a store that cannot be listed: its chunks fail when read
        return
    if complete:
        return
    grid = array.shards or array.chunks
    counts = [-(-int(n) // int(c)) for n, c in zip(array.shape, grid)]
    total = int(np.prod(counts))
    where = f"{array.nchunks - array.nchunks_initialized} of {array.nchunks} chunks"
    first: tuple[int, ...] | None = None
    root = getattr(array.store, "root", None)
    if root is not None:
        folder = Path(root) / array.path
        gone = [c for c in np.ndindex(*counts) if not (folder / array.metadata.encode_chunk_key(c)).is_file()]
        if gone:
            first, where = gone[0], f"{len(gone)} of {total} chunks"
    rows = ""
    if first is not None:
        a = first[0] * int(grid[0])
        b = min(int(array.shape[0]), a + int(grid[0]))
        label = first[0] if all(c == 1 for c in counts[1:]) else first  # chunked along the rows only: a number
        rows = f": chunk {label} ({_rows(a, b)})"
    raise ValueError(f"{path}: array {_name(component)}{rows} is missing from the store ({where} missing); refusing "
                     f"to read the fill value ({array.fill_value}) as data (was the store written completely?)")


def _zarr_dask(path: Path, node: Any, component: str) -> Any:
    """The array ``component`` of the opened store ``node`` ("" for a root array) as a dask array in the
    store's chunks, checked for missing chunks, reading through :class:`_ZarrBlocks`."""
    import dask.array as da
    from dask.base import tokenize

    array = node[component] if component else node
    if not hasattr(array, "nchunks"):
        raise ValueError(f"{path}: {component!r} is a group; expected an array")
    if array.ndim and array.shape[0] == 0:
        raise ValueError(f"{path}: array {_name(component)} has no rows (shape {tuple(array.shape)})")
    _missing_chunks(path, component, array)
    blocks = _ZarrBlocks(path, component, array)
    grid = tuple(int(c) for c in (array.shards or array.chunks))
    name = "eulerlab-zarr-" + tokenize(str(path.resolve()), component, blocks.shape, grid, os.stat(path).st_mtime_ns)
    return da.from_array(blocks, chunks=grid, name=name, lock=False, fancy=False,
                         meta=np.empty((0,) * array.ndim, dtype=array.dtype))


def lazy_matrices(path: str | Path, chunk: int) -> tuple[DaskArray, DaskArray | None]:
    """(matrices (n, 3, 3), timestamps (n,) or None) of a Zarr, Parquet or ``.npy`` file as dask arrays.

    Raises:
        ValueError: naming the file and what it holds instead of matrices.
        MissingLibrary: the dask extra is not installed.
    """
    return _lazy_rows(Path(path), chunk, key="matrices", tail=(3, 3),
                      expected="9 columns (a row-major matrix), or 10 with a first time column")


def lazy_quaternions(path: str | Path, chunk: int) -> tuple[DaskArray, DaskArray | None]:
    """(quaternions (n, 4) in the file's order of components, timestamps (n,) or None) of a Zarr
    store (an (n, 4) array, or a group holding ``quaternions`` and optionally ``timestamps``), a
    Parquet file (4 columns, or 5 with a first time column) or a ``.npy`` file ((n, 4), or (n, 5)
    with a first time column) as dask arrays.

    Raises:
        ValueError: naming the file and what it holds instead of quaternions.
        MissingLibrary: the dask extra is not installed.
    """
    return _lazy_rows(Path(path), chunk, key="quaternions", tail=(4,),
                      expected="4 columns (a quaternion), or 5 with a first time column")


def _lazy_rows(p: Path, chunk: int, *, key: str, tail: tuple[int, ...],
               expected: str) -> tuple[DaskArray, DaskArray | None]:
    """(rows (n, *tail), timestamps or None) of a Zarr, Parquet or ``.npy`` file of ``key``
    (``"matrices"``, ``"quaternions"``): flat rows of ``width`` numbers are reshaped to ``tail``, a
    ``.npy`` of ``width + 1`` columns or a Parquet file's first time column give the timestamps."""
    require("dask", STORES)
    import dask.array as da

    width = int(np.prod(tail))
    suffix = p.suffix.lower()
    _check_path(p, f"a Zarr store, a Parquet file or a .npy file of {key}")
    stamps = None
    if suffix == ".zarr":
        node = _zarr_group_or_array(p)
        if hasattr(node, "array_keys"):  # a group
            keys = set(node.array_keys())
            if key not in keys:
                raise ValueError(f"{p}: a Zarr group needs a {key!r} array (and optionally 'timestamps'); "
                                 f"it holds {sorted(keys)}")
            rows = _zarr_dask(p, node, key)
            if "timestamps" in keys:
                stamps = _real(p, "timestamps", _zarr_dask(p, node, "timestamps"), ())
        else:
            rows = _zarr_dask(p, node, "")
        if rows.ndim == 2 and rows.shape[1] == width:
            rows = rows.reshape(rows.shape[0], *tail)
        rows = _real(p, key, rows, tail)
    elif suffix == ".parquet":
        values, stamps = _parquet(p, (width,), expected)
        rows = values.reshape(values.shape[0], *tail)
    elif suffix == ".npy":
        from ._readers import _npy_check, _npy_header

        shape, _, dtype, offset = _npy_header(p)
        # a damaged or foreign .npy: one line, before mapping it
        if tail == (3, 3):
            _npy_check(p, shape, dtype, offset)
        else:
            _npy_check(p, shape, dtype, offset, widths=(width, width + 1), what=key)
        arr = np.load(p, mmap_mode="r", allow_pickle=False)
        if arr.shape == tail:
            arr = arr[None]
        if arr.shape[0] == 0:
            raise ValueError(f"{p}: no {key} found (an array of shape {arr.shape})")
        if arr.ndim == 2 and arr.shape[1] == width + 1 and len(tail) == 1:  # a first time column
            stamps = _real(p, "the first column", da.from_array(arr[:, 0], chunks=(chunk,)), ())
            arr = arr[:, 1:]
        if arr.ndim == 2 and arr.shape[1] == width:
            arr = arr.reshape(arr.shape[0], *tail)
        rows = _real(p, "the array", da.from_array(arr, chunks=(chunk, *tail)), tail)
    else:
        raise ValueError(f"{p}: {suffix!r} is not read lazily; expected {', '.join(LAZY_SUFFIXES)} or .npy")
    if stamps is not None and stamps.shape != (rows.shape[0],):
        raise ValueError(f"{p}: {stamps.shape[0]} timestamps for {rows.shape[0]} {key}")
    return rows, stamps


def lazy_vectors(path: str | Path, chunk: int) -> tuple[DaskArray, DaskArray, DaskArray | None]:
    """(body, reference (n, k, 3), timestamps or None) of a Zarr group or a Parquet file as dask arrays."""
    require("dask", STORES)
    p = Path(path)
    _check_path(p, "a Zarr group or a Parquet file of vector observations")
    stamps = None
    if p.suffix.lower() == ".zarr":
        node = _zarr_group_or_array(p)
        keys = set(node.array_keys()) if hasattr(node, "array_keys") else set()
        if not {"body", "reference"} <= keys:
            raise ValueError(f"{p}: a Zarr store of vectors is a group with 'body' and 'reference' arrays "
                             f"((n, k, 3)); it holds {sorted(keys) or 'one array'}")
        body = _zarr_dask(p, node, "body")
        k = body.shape[1] if body.ndim == 3 else 0
        body = _real(p, "body", body, (k, 3))
        reference = _real(p, "reference", _zarr_dask(p, node, "reference"), (k, 3))
        if "timestamps" in keys:
            stamps = _real(p, "timestamps", _zarr_dask(p, node, "timestamps"), ())
    elif p.suffix.lower() == ".parquet":
        values, stamps = _parquet(p, tuple(range(6, 6 * 256 + 1, 6)),
                                  "6 numbers per direction (body x, y, z, then reference x, y, z), or one more: a "
                                  "first time column")
        groups = values.reshape(values.shape[0], -1, 2, 3)
        body, reference = groups[:, :, 0], groups[:, :, 1]
    else:
        raise ValueError(f"{p}: vectors are read lazily from .zarr or .parquet, got {p.suffix!r}")
    return body, reference, stamps


def _parquet(p: Path, widths: tuple[int, ...], expected: str) -> tuple[Any, Any]:
    """(values (n, w), timestamps or None) of a Parquet file: one dask chunk per row group."""
    import dask
    import dask.array as da
    import pyarrow.parquet as pq

    try:
        meta = pq.ParquetFile(str(p), page_checksum_verification=True)
    except Exception as exc:  # noqa: BLE001 - pyarrow raises several types for a file it cannot read
        raise ValueError(f"{p}: not a Parquet file ({type(exc).__name__}: {exc})") from None
    names = list(meta.schema_arrow.names)
    timed = bool(names) and names[0].lower() in _TIME_NAMES
    data = names[1:] if timed else names
    if len(data) not in widths:
        raise ValueError(f"{p}: {len(names)} columns ({', '.join(names[:12])}{', ...' if len(names) > 12 else ''}); "
                         f"expected {expected}")
    for field in meta.schema_arrow:
        if not (field.type.num_fields == 0 and str(field.type).startswith(("int", "uint", "float", "double"))):
            raise ValueError(f"{p}: column {field.name!r} has type {field.type}; expected numbers")
    sizes = [meta.metadata.row_group(i).num_rows for i in range(meta.num_row_groups)]

    starts = np.cumsum([0, *sizes]).tolist()

    def group(i: int) -> np.ndarray:
        try:
            table = pq.ParquetFile(str(p), page_checksum_verification=True).read_row_group(i)
            return np.column_stack([table.column(j).to_numpy(zero_copy_only=False).astype(np.float64)
                                    for j in range(table.num_columns)])
        except Exception as exc:  # noqa: BLE001 - pyarrow raises several types for a damaged page
            what = str(exc).splitlines()[0][:200] if str(exc) else ""
            raise ValueError(f"{p}: row group {i} ({_rows(starts[i], starts[i + 1])}) cannot be read "
                             f"({type(exc).__name__}: {what}); the file is damaged") from None

    blocks = [da.from_delayed(dask.delayed(group, pure=True)(i), shape=(s, len(names)), dtype=np.float64)
              for i, s in enumerate(sizes) if s]
    if not blocks:
        raise ValueError(f"{p}: no rows")
    table = da.concatenate(blocks, axis=0)
    return (table[:, 1:], table[:, 0]) if timed else (table, None)


def _is_results(path: Path) -> bool:
    """Whether ``path`` is a store that eulerlab wrote as fit results (it carries :data:`RESULTS_MARK`)."""
    try:
        if path.suffix.lower() == ".zarr":
            import zarr

            mark = zarr.open_group(str(path), mode="r").attrs.get("eulerlab")
        else:
            import pyarrow.parquet as pq

            meta = pq.read_schema(str(path)).metadata or {}
            mark = json.loads(meta[b"eulerlab"]) if b"eulerlab" in meta else None
    except Exception:  # noqa: BLE001 - anything that cannot be opened as a store is not a results store
        return False
    return isinstance(mark, dict) and mark.get("kind") == RESULTS_MARK["kind"]


def _listing(path: Path) -> str:
    names = sorted(c.name + ("/" if c.is_dir() else "") for c in path.iterdir())
    return ", ".join(names[:4]) + (f" and {len(names) - 4} more" if len(names) > 4 else "")


def check_output(path: str | Path, inputs: Iterable[str | Path | None] = ()) -> None:
    """Refuse an ``--out`` path whose writing would remove or replace anything but an earlier result.

    Refused: a path that is one of ``inputs``, or lies inside one, or holds one (compared as resolved
    paths, so a symbolic link or another spelling of an input is caught); a symbolic link; an existing
    file or non-empty folder that is not a results store eulerlab wrote (:data:`RESULTS_MARK`). An
    absent path, an empty folder and an earlier results store (of the same format) may be written.

    Raises:
        ValueError: ``--out PATH: ...`` naming the path and why.
    """
    out = Path(path)
    text = repr(str(out))
    if out.suffix.lower() not in OUT_SUFFIXES:
        raise ValueError(f"--out {text}: expected a {' or '.join(OUT_SUFFIXES)} path")
    require("dask", f"--out {text}")
    target = out.resolve()
    for source in inputs:
        if source is None:
            continue
        src = Path(source).resolve()
        if target == src:
            raise ValueError(f"--out {text} is the input {str(source)!r}; writing the results there would destroy "
                             "it: give the output its own path")
        if src in target.parents:
            raise ValueError(f"--out {text} is inside the input {str(source)!r}; give the output a path outside it")
        if target in src.parents:
            raise ValueError(f"--out {text} holds the input {str(source)!r}; replacing it would destroy the input: "
                             "give the output its own path")
    if out.is_symlink():
        raise ValueError(f"--out {text} is a symbolic link (to {os.readlink(out)!r}); refusing to replace it: give "
                         "the path of a new or earlier results store")
    if not out.exists():
        return
    if out.is_dir() and not any(out.iterdir()):
        return  # an empty folder: nothing to lose
    kind = "folder" if out.is_dir() else "file"
    if (out.is_dir() if out.suffix.lower() == ".zarr" else out.is_file()) and _is_results(out):
        return
    holds = f" (it holds {_listing(out)})" if out.is_dir() else f" ({out.stat().st_size} bytes)"
    raise ValueError(f"--out {text} is an existing {kind} that is not an eulerlab {out.suffix.lower()[1:]} results "
                     f"store{holds}; refusing to replace it: give another path, or remove it yourself")


class ResultWriter:
    """Writes per-row fit results to ``--out`` (Zarr or Parquet) chunk by chunk, in row order, to a
    temporary name beside ``path`` renamed to ``path`` by :meth:`close` (nothing is left half-written
    on error). The store is marked with :data:`RESULTS_MARK`; ``path`` is checked by
    :func:`check_output` (against ``inputs``, the files and stores the command reads) both here and
    again in :meth:`close`, so only an earlier results store (or an empty folder) is ever replaced.

    Args:
        path: the ``.zarr`` or ``.parquet`` output.
        n: the number of rows; k: angles per row; has_t: whether timestamps are written.
        chunk: rows per Zarr chunk.
        inputs: the paths the command reads (never written, nor anything inside or around them).

    Raises:
        ValueError: naming the path and why it may not be written.
    """

    def __init__(self, path: str | Path, n: int, k: int, has_t: bool, chunk: int, *,
                 inputs: Iterable[str | Path | None] = ()):
        self.path = Path(path)
        self.inputs = tuple(inputs)
        check_output(self.path, self.inputs)
        self.kind = self.path.suffix.lower()[1:]
        self.tmp = self.path.with_name(f".{self.path.name}.{os.getpid()}.tmp")
        self.n, self.k, self.has_t = n, k, has_t
        self.done = 0
        self.closed = False
        if self.kind == "zarr":
            import zarr

            group = zarr.open_group(str(self.tmp), mode="w")
            group.attrs["eulerlab"] = dict(RESULTS_MARK)
            chunks = max(1, min(chunk, n))
            self.arrays = {name: group.create_array(name, shape=shape, chunks=(chunks, *shape[1:]), dtype=dtype)
                           for name, shape, dtype in self._layout()}
        else:
            self.writer: Any = None

    def _layout(self) -> list[tuple[str, tuple[int, ...], Any]]:
        n, k = self.n, self.k
        out = [("angles", (n, k), "f8"), ("stderr", (n, k), "f8"), ("residual", (n,), "f8"), ("status", (n,), str),
               ("locked", (n,), "bool"), ("converged", (n,), "bool")]
        return out + ([("timestamps", (n,), "f8")] if self.has_t else [])

    def write(self, rows: Rows, block: Block) -> None:
        """Append the rows of the next block (a :class:`~._sinks.Sink`): their columns
        (``rows.columns(block.timestamps)``)."""
        self.write_columns(rows.columns(block.timestamps if self.has_t else None))

    def write_columns(self, columns: Mapping[str, NDArray[np.generic]]) -> None:
        """Append the next chunk's rows, given as columns (``FitResult.columns``): ``angles`` and
        ``stderr`` (m, k), ``residual``, ``status``, ``locked``, ``converged`` (m,) and, when the
        store has them, ``timestamps`` (m,).

        Raises:
            ValueError: columns missing or unknown, or of other lengths than ``angles``.
        """
        layout = {name: (shape[1:], dtype) for name, shape, dtype in self._layout()}
        if set(columns) != set(layout):
            raise ValueError(f"{self.path}: the columns {sorted(columns)} do not match the store's {sorted(layout)}")
        rows = len(columns["angles"])
        cols = {name: np.asarray(columns[name], dtype=dtype) for name, (_, dtype) in layout.items()}
        bad = [name for name, v in cols.items() if v.shape != (rows, *layout[name][0])]
        if bad:
            raise ValueError(f"{self.path}: column {bad[0]!r} has shape {cols[bad[0]].shape}; expected "
                             f"{(rows, *layout[bad[0]][0])} (one entry per row of the chunk)")
        if self.kind == "zarr":
            for name, value in cols.items():
                self.arrays[name][self.done:self.done + rows] = value
        else:
            import pyarrow as pa
            import pyarrow.parquet as pq

            table: dict[str, Any] = {}
            if self.has_t:
                table["t"] = cols["timestamps"]
            for j in range(self.k):
                table[f"a{j + 1}"] = cols["angles"][:, j]
            for j in range(self.k):
                table[f"stderr_a{j + 1}"] = cols["stderr"][:, j]
            for name in ("residual", "status", "locked", "converged"):
                table[name] = cols[name]
            batch = pa.table(table).replace_schema_metadata({b"eulerlab": json.dumps(RESULTS_MARK).encode()})
            if self.writer is None:
                self.writer = pq.ParquetWriter(str(self.tmp), batch.schema, write_page_checksum=True)
            self.writer.write_table(batch)
        self.done += rows

    def close(self) -> None:
        """Finish and move the result into place, replacing an earlier results store (checked again
        now: the path may have changed while the fit ran). The earlier store is renamed aside first
        and removed only once the new one is in place."""
        if self.kind == "parquet" and self.writer is not None:
            self.writer.close()
            self.writer = None
        try:
            check_output(self.path, self.inputs)
        except ValueError:
            self.abort()
            raise
        if self.path.is_dir() and not any(self.path.iterdir()):
            self.path.rmdir()  # an empty folder (checked above): os.replace cannot put a file or store over it
        if self.path.exists():
            old = self.path.with_name(f".{self.path.name}.{os.getpid()}.old")
            os.replace(self.path, old)
            try:
                os.replace(self.tmp, self.path)
            except OSError:
                os.replace(old, self.path)
                raise
            if old.is_dir():
                shutil.rmtree(old)
            else:
                old.unlink()
        else:
            os.replace(self.tmp, self.path)
        self.closed = True

    def abort(self) -> None:
        """Remove the temporary result (after an error; nothing once :meth:`close` has run)."""
        if self.closed:
            return
        if self.kind == "parquet" and self.writer is not None:
            self.writer.close()
            self.writer = None
        if self.tmp.is_dir():
            shutil.rmtree(self.tmp, ignore_errors=True)
        elif self.tmp.exists():
            self.tmp.unlink()
