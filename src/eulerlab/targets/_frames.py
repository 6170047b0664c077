"""The channel between eulerlab and its worker processes: authenticated frames that decode
without pickle, and the small shared progress record (the row the worker is on, the rows its
call covers, and how many answers it has finished writing).

A frame (both directions; little-endian)::

    magic     4 bytes    b"ELWp" (eulerlab -> worker) or b"ELWw" (worker -> eulerlab)
    H         uint32     length of the header
    B         uint64     length of the body
    seq       uint64     the frame's number in its direction (0, 1, 2, ...)
    crc       uint32     CRC-32 of the body (0 where the MAC covers the body)
    (zero)    uint32
    header    H bytes    UTF-8 JSON describing the value (padded with spaces to a multiple of 8)
    body      B bytes    the arrays' raw bytes, one after the other, each padded to 8 bytes
    mac       32 bytes   HMAC-SHA256(key, magic .. header), and the body too if :data:`MAC_BODY`

The key is 32 random bytes the parent writes on the worker's stdin before the first frame. A
frame whose magic, lengths (H + B at most :data:`MAX_FRAME_BYTES`, 1 GiB), number, MAC, CRC or
content is wrong raises :class:`BadFrame`; nothing of a frame is decoded before its MAC (and CRC)
check out, and decoding builds only the protocol's types: dict (str keys), list, tuple, str, int,
float, bool, None, NumPy scalars and arrays of booleans, numbers or fixed-width strings (never
object arrays). Arrays cross as raw bytes (their dtype's own byte order) plus dtype and shape and
come back as writable views of the received buffer (``np.frombuffer``), so a batch is copied once
per direction at most. The MAC stops stray or forged bytes on the channel; it cannot stop a
target that reads the key out of its own worker's memory, which is why decoding never runs code.

By default (:data:`MAC_BODY` False) the MAC covers the prefix and the header, and the prefix's
CRC-32 binds the body: a frame that passes needs the key (for the header of the current frame
number), and whoever has the key, having read it out of the worker's memory, could MAC any body as
well, so hashing the body adds no protection against the target, only cost. Measured on 20,000-row
calls of eulerlab's own target (best of 15, two runs, 2026-12-17, this 2-core machine): the pickle
channel 14.8..16.0 ms per call, HMAC over every byte 17.5..22.3 ms (HMAC-SHA256 runs at 170-300 MB/s
on CPUs without SHA instructions), header MAC + CRC-32 7.5..11.8 ms. ``MAC_BODY = True`` (both
sides import it) MACs every byte.
"""

from __future__ import annotations

import hmac
import json
import mmap
import os
import re
import struct
import zlib
from hashlib import sha256
from typing import Any

import numpy as np

__all__ = ["KEY_BYTES", "MAC_BODY", "MAX_FRAME_BYTES", "PROGRESS_BYTES", "BadFrame", "Channel", "FrameReader",
           "Progress", "decode", "encode", "pack_argument", "read_exactly", "unpack_argument"]

#: bytes of the channel's key
KEY_BYTES = 32
#: header plus body of one frame at most (1 GiB): a longer announced frame is a bad frame, a
#: longer value a ValueError when sent (about 12 million rows of 3x3 float64 matrices)
MAX_FRAME_BYTES = 1 << 30
PROGRESS_BYTES = 24
#: the MAC covers the body too (default: a CRC-32 in the authenticated prefix binds it; see above)
MAC_BODY = False
TO_WORKER, TO_PARENT = b"ELWp", b"ELWw"

_PREFIX = struct.Struct("<4sIQQII")
_MAC_BYTES = 32
_CHUNK = 1 << 20  # write and hash big bodies a MiB at a time
_DTYPE = re.compile(r"[<>|][?biufcSU][0-9]{1,5}")
_KINDS = "biufcSU"


class BadFrame(Exception):  # noqa: N818 - a finding about the channel, named for what it is
    """What arrived on the channel is not a frame of the other side (its text says what is wrong)."""


# -- values <-> JSON header + raw body -------------------------------------------------------------


def encode(obj: Any) -> tuple[bytes, list[memoryview]]:
    """(header, body pieces) of ``obj``; ValueError naming a value the channel cannot carry."""
    pieces: list[memoryview] = []
    pos = [0]

    def array(a: np.ndarray) -> list[Any]:
        if a.dtype.kind not in _KINDS or a.dtype.hasobject or not _DTYPE.fullmatch(a.dtype.str):
            raise ValueError(f"cannot send an array of dtype {a.dtype} to or from the worker process "
                             "(only booleans, numbers and fixed-width strings)")
        if not a.flags.c_contiguous:
            a = a.copy(order="C")
        ref = [a.dtype.str, list(a.shape), pos[0]]
        if a.nbytes:
            pieces.append(a.reshape(-1).view(np.uint8).data)
            pad = -a.nbytes % 8
            if pad:
                pieces.append(memoryview(b"\0" * pad))
            pos[0] += a.nbytes + pad
        return ref

    def enc(x: Any) -> Any:
        if x is None or isinstance(x, bool | str):
            return x
        if isinstance(x, np.ndarray):
            return {"$a": array(x)}
        if isinstance(x, np.generic):
            return {"$s": array(np.asarray(x))}
        if isinstance(x, int):
            return int(x)
        if isinstance(x, float):
            return float(x)
        if isinstance(x, list):
            return [enc(v) for v in x]
        if isinstance(x, tuple):
            return {"$t": [enc(v) for v in x]}
        if isinstance(x, dict):
            bad = [k for k in x if not isinstance(k, str)]
            if bad:
                raise ValueError(f"cannot send a dict with the key {bad[0]!r} to or from the worker process "
                                 "(only string keys)")
            return {"$d": {k: enc(v) for k, v in x.items()}}
        raise ValueError(f"cannot send {type(x).__name__} {_short(x)} to or from the worker process (only "
                         "None, bool, int, float, str, list, tuple, dict, NumPy scalars and arrays)")

    text = json.dumps(enc(obj), separators=(",", ":")).encode()
    return text + b" " * (-len(text) % 8), pieces


def decode(header: bytes | memoryview, body: Any) -> Any:
    """The value :func:`encode` described; ``body`` is a writable buffer (arrays are views of it).
    BadFrame when the header is not such a description or does not match the body."""
    try:
        tree = json.loads(bytes(header).decode("utf-8"))
    except (UnicodeDecodeError, ValueError, RecursionError) as exc:
        raise BadFrame(f"the header is not JSON ({exc})") from None
    size = len(memoryview(body))
    pos = [0]

    def array(ref: Any) -> np.ndarray:
        if not (isinstance(ref, list) and len(ref) == 3 and isinstance(ref[0], str) and isinstance(ref[1], list)
                and type(ref[2]) is int):
            raise BadFrame(f"bad array reference {_short(ref)}")
        dtype_str, shape, offset = ref
        if not _DTYPE.fullmatch(dtype_str) or not all(type(n) is int and n >= 0 for n in shape) or len(shape) > 32:
            raise BadFrame(f"bad array dtype or shape {_short(ref)}")
        dtype = np.dtype(dtype_str)
        count = 1
        for n in shape:
            count *= n
        nbytes = count * dtype.itemsize
        if offset != pos[0] or offset + nbytes > size:
            raise BadFrame(f"array {_short(ref)} does not fit the body ({size} bytes, next array at {pos[0]})")
        pos[0] += nbytes + (-nbytes % 8)
        if not nbytes:
            return np.zeros(shape, dtype)
        return np.frombuffer(body, dtype, count, offset).reshape(shape)

    def dec(x: Any) -> Any:
        if x is None or isinstance(x, bool | int | float | str):
            return x
        if isinstance(x, list):
            return [dec(v) for v in x]
        if isinstance(x, dict) and len(x) == 1:
            (tag, value), = x.items()
            if tag == "$a":
                return array(value)
            if tag == "$s":
                return array(value)[()]
            if tag == "$t" and isinstance(value, list):
                return tuple(dec(v) for v in value)
            if tag == "$d" and isinstance(value, dict):
                return {k: dec(v) for k, v in value.items()}
        raise BadFrame(f"unknown value {_short(x)} in the header")

    try:
        value = dec(tree)
    except RecursionError:
        raise BadFrame("the header nests too deep") from None
    except (ValueError, TypeError) as exc:  # e.g. a shape NumPy refuses
        raise BadFrame(f"bad value in the header ({exc})") from None
    if pos[0] != size:
        raise BadFrame(f"the header describes {pos[0]} bytes of arrays, the body has {size}")
    return value


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


# -- frames ----------------------------------------------------------------------------------------


class FrameReader:
    """Frames from one direction of a channel, read as bytes arrive (blocking or not).

    Args:
        key: the channel's key.
        magic: the magic of the frames expected (:data:`TO_WORKER` or :data:`TO_PARENT`).
        mac_body: the MAC covers the body (else the prefix's CRC-32 does); as the sender's.
    """

    def __init__(self, key: bytes, magic: bytes, *, mac_body: bool = MAC_BODY):
        self._key, self._magic, self._seq, self._mac_body = key, magic, 0, mac_body
        self._crc, self._want_crc = 0, 0
        self._prefix = bytearray(_PREFIX.size)
        self._have = 0  # bytes of the prefix, then of the payload, read so far
        self._payload: Any = None  # header + body + mac, once the prefix has been read
        self._view: memoryview | None = None
        self._mac: Any = None
        self._header_len = 0
        self._ready: list[Any] = []

    @property
    def in_frame(self) -> bool:
        """True when part of a frame has arrived, not all of it."""
        return self._have > 0

    @property
    def progress(self) -> tuple[int, int]:
        """(bytes of the current frame received, bytes announced; 0 until its prefix is complete)."""
        if self._view is None:
            return self._have, 0
        return _PREFIX.size + self._have, _PREFIX.size + len(self._view)

    def read_from(self, fd: int) -> int:
        """Read what ``fd`` has (at most the rest of the current frame); the bytes read, 0 at end
        of file. BadFrame as soon as what arrived cannot be a frame."""
        if self._view is None:
            n = os.readv(fd, [memoryview(self._prefix)[self._have :]])
            self._have += n
            if n and self._have >= 4 and bytes(self._prefix[:4]) != self._magic:
                raise BadFrame(f"bad magic {bytes(self._prefix[: min(self._have, 16)])!r}, expected {self._magic!r}")
            if self._have == _PREFIX.size:
                self._start()
            return n
        n = os.readv(fd, [self._view[self._have :]])
        end = len(self._view) - _MAC_BYTES
        if self._have < end:
            if self._mac_body or self._have < self._header_len:
                stop = min(self._have + n, end if self._mac_body else self._header_len)
                self._mac.update(self._view[self._have : stop])
            if not self._mac_body:
                start = max(self._have, self._header_len)
                if start < min(self._have + n, end):
                    self._crc = zlib.crc32(self._view[start : min(self._have + n, end)], self._crc)
        self._have += n
        if self._have == len(self._view):
            self._finish()
        return n

    def _start(self) -> None:
        _, header_len, body_len, seq, self._want_crc, _ = _PREFIX.unpack(self._prefix)
        if header_len + body_len > MAX_FRAME_BYTES:
            raise BadFrame(f"a frame of {header_len + body_len} bytes announced; the limit is {MAX_FRAME_BYTES}")
        if seq != self._seq:
            raise BadFrame(f"frame number {seq}, expected {self._seq}")
        total = header_len + body_len + _MAC_BYTES
        # a big buffer is an anonymous mapping: its pages cost memory only once bytes arrive
        self._payload = bytearray(total) if total <= _CHUNK else mmap.mmap(-1, total)
        self._view = memoryview(self._payload)
        self._mac = hmac.new(self._key, bytes(self._prefix), sha256)
        self._header_len, self._have, self._crc = header_len, 0, 0

    def _finish(self) -> None:
        assert self._view is not None
        view, payload, mac, header_len = self._view, self._payload, self._mac, self._header_len
        self._view = self._payload = self._mac = None
        self._have = 0
        if not hmac.compare_digest(mac.digest(), view[-_MAC_BYTES:]):
            raise BadFrame("the MAC does not match (not written by the other side)")
        if not self._mac_body and self._crc != self._want_crc:
            raise BadFrame(f"the body's CRC-32 is {self._crc:#010x}, its prefix says {self._want_crc:#010x}")
        self._seq += 1
        body = view[header_len:-_MAC_BYTES]
        self._ready.append(decode(view[:header_len], body if len(body) else bytearray()))
        del payload  # the arrays keep what they need of it

    def take(self) -> tuple[bool, Any]:
        """(True, the oldest complete frame's value) or (False, None) when none is complete."""
        return (True, self._ready.pop(0)) if self._ready else (False, None)

    def read_frame(self, fd: int) -> Any:
        """The next value (blocking); EOFError when the other side closed, BadFrame on garbage."""
        while True:
            ok, value = self.take()
            if ok:
                return value
            if not self.read_from(fd):
                raise EOFError("the other side closed the channel")


class Channel:
    """One side of a worker's channel: sends frames on ``out_fd``, reads frames from ``in_fd``.

    Args:
        key: the channel's key (:data:`KEY_BYTES` random bytes).
        parent: True on eulerlab's side (sends :data:`TO_WORKER` frames), False in the worker.
        mac_body: the MAC covers each body (else a CRC-32 in the authenticated prefix does).
    """

    def __init__(self, key: bytes, in_fd: int, out_fd: int, *, parent: bool, mac_body: bool = MAC_BODY):
        if len(key) != KEY_BYTES:
            raise ValueError(f"the channel key must be {KEY_BYTES} bytes, got {len(key)}")
        self.in_fd, self.out_fd = in_fd, out_fd
        self._key, self._seq, self._mac_body = key, 0, mac_body
        self._magic = TO_WORKER if parent else TO_PARENT
        self.reader = FrameReader(key, TO_PARENT if parent else TO_WORKER, mac_body=mac_body)

    def send(self, obj: Any) -> None:
        """Write one value (blocking). ValueError (before anything is written) for a value the
        channel cannot carry or one larger than :data:`MAX_FRAME_BYTES`."""
        header, pieces = encode(obj)
        body_len = sum(len(p) for p in pieces)
        if len(header) + body_len > MAX_FRAME_BYTES:
            raise ValueError(f"a frame of {len(header) + body_len} bytes is more than the channel's limit "
                             f"of {MAX_FRAME_BYTES} bytes; send fewer rows at a time")
        crc = 0
        if not self._mac_body:
            for piece in pieces:
                crc = zlib.crc32(piece, crc)
        prefix = _PREFIX.pack(self._magic, len(header), body_len, self._seq, crc, 0)
        self._seq += 1
        mac = hmac.new(self._key, prefix, sha256)
        mac.update(header)
        if body_len <= _CHUNK:  # small frames: one write
            body = b"".join(pieces)
            if self._mac_body:
                mac.update(body)
            _write_all(self.out_fd, prefix + header + body + mac.digest())
            return
        _write_all(self.out_fd, prefix + header)
        for piece in pieces:
            for start in range(0, len(piece), _CHUNK):
                chunk = piece[start : start + _CHUNK]
                if self._mac_body:
                    mac.update(chunk)
                _write_all(self.out_fd, chunk)
        _write_all(self.out_fd, mac.digest())

    def recv(self) -> Any:
        """The next value from the other side (blocking); EOFError, BadFrame."""
        return self.reader.read_frame(self.in_fd)


def _write_all(fd: int, data: bytes | memoryview) -> None:
    view = memoryview(data)
    while view:
        view = view[os.write(fd, view) :]


def read_exactly(fd: int, n: int) -> bytes:
    """``n`` bytes from ``fd`` (blocking); EOFError if it ends first."""
    chunks, left = [], n
    while left:
        chunk = os.read(fd, left)
        if not chunk:
            raise EOFError("the other side closed the channel")
        chunks.append(chunk)
        left -= len(chunk)
    return b"".join(chunks)


# -- progress --------------------------------------------------------------------------------------


class Progress:
    """Three int64 in a file both sides map: the row being computed, the rows its call covers, and the
    answers the worker has finished writing (so the parent can tell a frame that will never be
    complete from one still arriving)."""

    def __init__(self, fd: int):
        """Map the first :data:`PROGRESS_BYTES` of the file open on ``fd`` (which stays open)."""
        self._map = mmap.mmap(fd, PROGRESS_BYTES)

    def set(self, row: int, count: int) -> None:
        self._map[:16] = struct.pack("<qq", row, count)

    def get(self) -> tuple[int, int]:
        row, count = struct.unpack("<qq", self._map[:16])
        return int(row), int(count)

    def reset(self) -> None:
        """Row 0 of 1, nothing written (a fresh worker)."""
        self._map[:PROGRESS_BYTES] = struct.pack("<qqq", 0, 1, 0)

    def mark_sent(self) -> None:
        """One more answer completely written (the worker, after each frame)."""
        self._map[16:24] = struct.pack("<q", self.sent() + 1)

    def sent(self) -> int:
        return int(struct.unpack("<q", self._map[16:24])[0])

    def close(self) -> None:
        self._map.close()


# -- raw-call arguments -----------------------------------------------------------------------------


def pack_argument(arg: Any) -> tuple[Any, ...]:
    """An argument for a raw call, with what sending an array's values would lose: its memory
    layout (Fortran order, a strided view) and its read-only flag."""
    if not isinstance(arg, np.ndarray):
        return ("plain", arg)
    fortran = bool(arg.flags.f_contiguous and not arg.flags.c_contiguous)
    strided = not (arg.flags.c_contiguous or arg.flags.f_contiguous)
    return ("ndarray", np.array(arg), bool(arg.flags.writeable), strided, fortran)


def unpack_argument(packed: tuple[Any, ...]) -> Any:
    """The argument :func:`pack_argument` described, rebuilt with the same layout and flags."""
    if packed[0] == "plain":
        return packed[1]
    _, data, writeable, strided, fortran = packed
    arr = np.array(data, order="F" if fortran else "C")
    if strided:
        big = np.zeros(tuple(2 * n for n in data.shape), dtype=data.dtype)
        arr = big[tuple(slice(None, None, 2) for _ in data.shape)]
        arr[...] = data
    if not writeable:
        arr.flags.writeable = False
    return arr
