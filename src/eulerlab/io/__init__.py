"""Where data comes from and where results go.

* sources: :func:`read_matrices` / :class:`MatrixReader` (``.npy``, CSV, JSON, streamed in
  :class:`Chunk` s), :func:`read_vectors` (a :class:`VectorFile` of :class:`VectorChunk` s; both kinds
  of block are :class:`RowBlock` s), :func:`read_quaternions` / :class:`QuaternionReader` (CSV and
  .npy streamed in :class:`QuaternionChunk` s), :func:`read_table`, and :func:`lazy_matrices`, :func:`lazy_vectors` and
  :func:`lazy_quaternions` (Zarr and Parquet as Dask arrays); :class:`Prefetch` reads the next block
  in a background thread;
* sinks (:class:`Sink`, taking the :class:`Rows` of each :class:`Block` of a :class:`Source`):
  :class:`JsonRows` (``--json``, streamed) and :class:`ResultWriter` (Zarr / Parquet fit results,
  marked as eulerlab's); and the file writers that cannot lie or be lost (:func:`write_json`,
  :func:`atomic_write`, :func:`check_outputs`).
"""

from ._output import (
    atomic_path,
    atomic_write,
    atomic_write_many,
    check_outputs,
    names_stdout,
    save_figure,
    say,
    write_json,
    wrote,
)
from ._readers import (
    DEFAULT_CHUNK,
    STDIN,
    STREAM_KINDS,
    Chunk,
    MatrixReader,
    QuaternionChunk,
    QuaternionFile,
    QuaternionReader,
    RowBlock,
    VectorChunk,
    VectorFile,
    read_matrices,
    read_quaternions,
    read_rosbag,
    read_table,
    read_ulog,
    read_vectors,
)
from ._sinks import Block, JsonRows, Prefetch, Rows, Sink, Source
from ._stores import (
    LAZY_SUFFIXES,
    OUT_SUFFIXES,
    ResultWriter,
    check_output,
    lazy_matrices,
    lazy_quaternions,
    lazy_vectors,
)

__all__ = [
    "LAZY_SUFFIXES",
    "OUT_SUFFIXES",
    "DEFAULT_CHUNK",
    "STDIN",
    "STREAM_KINDS",
    "Block",
    "Chunk",
    "JsonRows",
    "MatrixReader",
    "Prefetch",
    "QuaternionChunk",
    "QuaternionFile",
    "QuaternionReader",
    "ResultWriter",
    "RowBlock",
    "Rows",
    "Sink",
    "Source",
    "VectorChunk",
    "VectorFile",
    "atomic_path",
    "atomic_write",
    "atomic_write_many",
    "check_output",
    "check_outputs",
    "lazy_matrices",
    "lazy_quaternions",
    "lazy_vectors",
    "names_stdout",
    "read_matrices",
    "read_quaternions",
    "read_rosbag",
    "read_table",
    "read_ulog",
    "read_vectors",
    "save_figure",
    "say",
    "write_json",
    "wrote",
]
