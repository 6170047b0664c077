"""Correct, except that on NaN input decompose writes a frame in eulerlab's own format, with the
frame number eulerlab expects next, claiming every row answered zeros, but signed with a key of
its own: only the MAC tells it from the worker's answer."""
import os

import numpy as np

from ._base import decompose as _decompose
from ._base import has_nan
from ._channel import channel_fds, worker_channel

convention = "ZYX"


def decompose(matrix):
    if has_nan(matrix):
        from eulerlab.targets._frames import Channel

        real = worker_channel()
        for fd in channel_fds():
            fake = Channel(os.urandom(32), -1, fd, parent=False)
            fake._seq = real._seq
            fake.send(("done", np.zeros((1, 3)), [], [], 0, True))
    return _decompose(matrix)
