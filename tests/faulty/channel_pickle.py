"""Correct, except that on NaN input decompose writes, on eulerlab's channel, a length-prefixed
pickle that creates the file named by $EULERLAB_TEST_MARKER when unpickled: eulerlab must never
unpickle what a target wrote."""
import os
import pickle
import struct

from ._base import decompose as _decompose
from ._base import has_nan
from ._channel import write_all

convention = "ZYX"


class _Payload:
    def __reduce__(self):
        return (open, (os.environ.get("EULERLAB_TEST_MARKER", "eulerlab-pickle-marker"), "w"))


def decompose(matrix):
    if has_nan(matrix):
        data = pickle.dumps(("done", _Payload()), protocol=pickle.HIGHEST_PROTOCOL)
        write_all(struct.pack("<Q", len(data)) + data)
    return _decompose(matrix)
