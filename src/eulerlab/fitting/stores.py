"""Out-of-core files for ``eulerlab fit``: Zarr and Parquet (and ``.npy`` memory-mapped) read as dask
arrays, and the per-row results written back to Zarr or Parquet one chunk at a time (the ``dask``
extra: ``pip install 'eulerlab[dask]'``).

Inputs (never guessed):

* Zarr: an array of shape (n, 3, 3) or (n, 9), or a group holding ``matrices`` (and optionally
  ``timestamps`` (n,)); for ``--vectors`` a group holding ``body`` and ``reference`` (n, k, 3)
  (optionally ``timestamps``). Read in the store's own chunks along the first axis.
* Parquet: 9 numeric columns (a row-major matrix), or 10 with the first named ``t``, ``time`` or
  ``timestamp``; for ``--vectors`` 6 k or 6 k + 1 columns as in CSV. Read one row group per chunk.
* ``.npy``: memory-mapped, in chunks of ``chunk`` rows.

Outputs (``--out``): Zarr (a group of arrays: ``angles`` (n, k), ``stderr``, ``residual``, ``status``,
``locked``, ``converged`` and ``timestamps`` if read) or Parquet (one column per number: ``a1``..,
``stderr_a1``.., ``residual``, ``status``, ``locked``, ``converged``, ``t``), one row group per chunk,
written to a temporary name and renamed when complete.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["LAZY_SUFFIXES", "OUT_SUFFIXES", "ResultWriter", "lazy_matrices", "lazy_vectors"]

#: input files read as dask arrays
LAZY_SUFFIXES = (".zarr", ".parquet")
#: ``--out`` formats
OUT_SUFFIXES = (".zarr", ".parquet")
_TIME_NAMES = ("t", "time", "timestamp")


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


def lazy_matrices(path: str | Path, chunk: int) -> tuple[Any, Any]:
    """(matrices (n, 3, 3), timestamps (n,) or None) of a Zarr, Parquet or ``.npy`` file as dask arrays.

    Raises:
        ValueError: naming the file and what it holds instead of matrices.
    """
    import dask.array as da

    p = Path(path)
    suffix = p.suffix.lower()
    _check_path(p, "a Zarr store, a Parquet file or a .npy file of matrices")
    stamps = None
    if suffix == ".zarr":
        node = _zarr_group_or_array(p)
        if hasattr(node, "array_keys"):  # a group
            keys = set(node.array_keys())
            if "matrices" not in keys:
                raise ValueError(f"{p}: a Zarr group needs a 'matrices' array (and optionally 'timestamps'); "
                                 f"it holds {sorted(keys)}")
            m = da.from_zarr(str(p), component="matrices")
            if "timestamps" in keys:
                stamps = _real(p, "timestamps", da.from_zarr(str(p), component="timestamps"), ())
        else:
            m = da.from_zarr(str(p))
        if m.ndim == 2 and m.shape[1] == 9:
            m = m.reshape(m.shape[0], 3, 3)
        m = _real(p, "matrices", m, (3, 3))
    elif suffix == ".parquet":
        values, stamps = _parquet(p, (9,), "9 columns (a row-major matrix), or 10 with a first time column")
        m = values.reshape(values.shape[0], 3, 3)
    elif suffix == ".npy":
        arr = np.load(p, mmap_mode="r", allow_pickle=False)
        if arr.ndim == 2 and arr.shape[1] == 9:
            arr = arr.reshape(arr.shape[0], 3, 3)
        m = _real(p, "the array", da.from_array(arr, chunks=(chunk, 3, 3)), (3, 3))
    else:
        raise ValueError(f"{p}: {suffix!r} is not read lazily; expected {', '.join(LAZY_SUFFIXES)} or .npy")
    if stamps is not None and stamps.shape != (m.shape[0],):
        raise ValueError(f"{p}: {stamps.shape[0]} timestamps for {m.shape[0]} matrices")
    return m, stamps


def lazy_vectors(path: str | Path, chunk: int) -> tuple[Any, Any, Any]:
    """(body, reference (n, k, 3), timestamps or None) of a Zarr group or a Parquet file as dask arrays."""
    import dask.array as da

    p = Path(path)
    _check_path(p, "a Zarr group or a Parquet file of vector observations")
    stamps = None
    if p.suffix.lower() == ".zarr":
        node = _zarr_group_or_array(p)
        keys = set(node.array_keys()) if hasattr(node, "array_keys") else set()
        if not {"body", "reference"} <= keys:
            raise ValueError(f"{p}: a Zarr store of vectors is a group with 'body' and 'reference' arrays "
                             f"((n, k, 3)); it holds {sorted(keys) or 'one array'}")
        body = da.from_zarr(str(p), component="body")
        k = body.shape[1] if body.ndim == 3 else 0
        body = _real(p, "body", body, (k, 3))
        reference = _real(p, "reference", da.from_zarr(str(p), component="reference"), (k, 3))
        if "timestamps" in keys:
            stamps = _real(p, "timestamps", da.from_zarr(str(p), component="timestamps"), ())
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
        meta = pq.ParquetFile(str(p))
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

    def group(i: int) -> np.ndarray:
        table = pq.ParquetFile(str(p)).read_row_group(i)
        return np.column_stack([table.column(j).to_numpy(zero_copy_only=False).astype(np.float64)
                                for j in range(table.num_columns)])

    blocks = [da.from_delayed(dask.delayed(group, pure=True)(i), shape=(s, len(names)), dtype=np.float64)
              for i, s in enumerate(sizes) if s]
    if not blocks:
        raise ValueError(f"{p}: no rows")
    table = da.concatenate(blocks, axis=0)
    return (table[:, 1:], table[:, 0]) if timed else (table, None)


class ResultWriter:
    """Writes per-row fit results to ``--out`` (Zarr or Parquet) chunk by chunk, in row order, to a
    temporary name renamed to ``path`` by :meth:`close` (nothing is left half-written on error)."""

    def __init__(self, path: str | Path, n: int, k: int, has_t: bool, chunk: int):
        self.path = Path(path)
        suffix = self.path.suffix.lower()
        if suffix not in OUT_SUFFIXES:
            raise ValueError(f"--out {str(self.path)!r}: expected a {' or '.join(OUT_SUFFIXES)} path")
        self.kind = suffix[1:]
        self.tmp = self.path.with_name(f".{self.path.name}.{os.getpid()}.tmp")
        self.n, self.k, self.has_t = n, k, has_t
        self.done = 0
        self.closed = False
        if self.kind == "zarr":
            import zarr

            group = zarr.open_group(str(self.tmp), mode="w")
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

    def write(self, res: Any, stamps: np.ndarray | None) -> None:
        """Append the rows of the numpy FitResult ``res`` (the next chunk) and their timestamps."""
        rows = len(res.status)
        cols = {"angles": res.angles, "stderr": res.stderr, "residual": res.residual,
                "status": np.asarray(res.status, dtype=str), "locked": res.locked.astype(bool),
                "converged": res.converged.astype(bool)}
        if self.has_t:
            cols["timestamps"] = np.asarray(stamps, dtype=np.float64)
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
            batch = pa.table(table)
            if self.writer is None:
                self.writer = pq.ParquetWriter(str(self.tmp), batch.schema)
            self.writer.write_table(batch)
        self.done += rows

    def close(self) -> None:
        """Finish and move the result into place (replacing an older one)."""
        if self.kind == "parquet" and self.writer is not None:
            self.writer.close()
        if self.path.is_dir():
            shutil.rmtree(self.path)
        os.replace(self.tmp, self.path)
        self.closed = True

    def abort(self) -> None:
        """Remove the temporary result (after an error; nothing once :meth:`close` has run)."""
        if self.closed:
            return
        if self.kind == "parquet" and self.writer is not None:
            self.writer.close()
        if self.tmp.is_dir():
            shutil.rmtree(self.tmp, ignore_errors=True)
        elif self.tmp.exists():
            self.tmp.unlink()
