"""Length-prefixed pickle frames between eulerlab and its worker processes, and the small shared
progress record (which row the worker is on, and how many rows the current call covers)."""

from __future__ import annotations

import mmap
import os
import pickle
import struct
from typing import IO, Any

__all__ = ["PROGRESS_BYTES", "Progress", "pack_argument", "read_frame", "split_frame", "unpack_argument",
           "write_frame"]

_HEADER = struct.Struct("<Q")
PROGRESS_BYTES = 16


def write_frame(out: IO[bytes], obj: Any) -> None:
    """Send one object."""
    data = pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL)
    out.write(_HEADER.pack(len(data)) + data)
    out.flush()


def read_frame(inp: IO[bytes]) -> Any:
    """Receive one object (blocking); EOFError when the other side is gone."""
    head = _read_exactly(inp, _HEADER.size)
    return pickle.loads(_read_exactly(inp, _HEADER.unpack(head)[0]))


def split_frame(buf: bytearray) -> bytes | None:
    """The first complete frame's payload of a receive buffer, removed from it (None: not yet)."""
    if len(buf) < _HEADER.size:
        return None
    end = _HEADER.size + _HEADER.unpack(buf[: _HEADER.size])[0]
    if len(buf) < end:
        return None
    data = bytes(buf[_HEADER.size : end])
    del buf[:end]
    return data


def _read_exactly(inp: IO[bytes], n: int) -> bytes:
    chunks, left = [], n
    while left:
        chunk = inp.read(left)
        if not chunk:
            raise EOFError("the other side closed the channel")
        chunks.append(chunk)
        left -= len(chunk)
    return b"".join(chunks)


class Progress:
    """Two int64 in a shared file: the row being computed and the rows its call covers."""

    def __init__(self, path: str):
        fd = os.open(path, os.O_RDWR)
        try:
            self._map = mmap.mmap(fd, PROGRESS_BYTES)
        finally:
            os.close(fd)

    def set(self, row: int, count: int) -> None:
        self._map[:PROGRESS_BYTES] = struct.pack("<qq", row, count)

    def get(self) -> tuple[int, int]:
        row, count = struct.unpack("<qq", self._map[:PROGRESS_BYTES])
        return int(row), int(count)

    def close(self) -> None:
        self._map.close()


def pack_argument(arg: Any) -> tuple[Any, ...]:
    """An argument for a raw call, with what pickling would lose: an array's memory layout
    (Fortran order, a strided view) and its read-only flag."""
    import numpy as np

    if not isinstance(arg, np.ndarray):
        return ("plain", arg)
    fortran = bool(arg.flags.f_contiguous and not arg.flags.c_contiguous)
    strided = not (arg.flags.c_contiguous or arg.flags.f_contiguous)
    return ("ndarray", np.array(arg), bool(arg.flags.writeable), strided, fortran)


def unpack_argument(packed: tuple[Any, ...]) -> Any:
    """The argument :func:`pack_argument` described, rebuilt with the same layout and flags."""
    import numpy as np

    if packed[0] == "plain":
        return packed[1]
    _, data, writeable, strided, fortran = packed
    arr = np.asfortranarray(data) if fortran else np.ascontiguousarray(data)
    if strided:
        big = np.zeros(tuple(2 * n for n in data.shape), dtype=data.dtype)
        arr = big[tuple(slice(None, None, 2) for _ in data.shape)]
        arr[...] = data
    if not writeable:
        arr.flags.writeable = False
    return arr
