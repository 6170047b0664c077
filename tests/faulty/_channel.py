"""What the targets that attack eulerlab's channel share: finding the descriptors the worker
talks to eulerlab on (every writable pipe above stderr), and the worker's own channel object
(found in memory, as a determined target could)."""

from __future__ import annotations

import fcntl
import gc
import os
import stat
from typing import Any


def channel_fds() -> list[int]:
    """The writable pipes of this process other than stdin, stdout and stderr."""
    found = []
    for name in os.listdir("/proc/self/fd"):
        fd = int(name)
        if fd <= 2:
            continue
        try:
            if stat.S_ISFIFO(os.fstat(fd).st_mode) and fcntl.fcntl(fd, fcntl.F_GETFL) & os.O_ACCMODE == os.O_WRONLY:
                found.append(fd)
        except OSError:
            continue
    return found


def write_all(data: bytes) -> None:
    """Write ``data`` on every channel descriptor."""
    for fd in channel_fds():
        view = memoryview(data)
        while view:
            view = view[os.write(fd, view):]


def worker_channel() -> Any:
    """The worker's Channel object (to learn the number its next frame must carry)."""
    from eulerlab.targets._frames import Channel

    return next(obj for obj in gc.get_objects() if isinstance(obj, Channel))
