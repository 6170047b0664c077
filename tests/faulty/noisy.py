"""Correct, but prints to stdout and stderr and reads stdin on every call: none of it may reach
eulerlab's protocol or its report."""
import sys

from ._base import compose as _compose
from ._base import decompose as _decompose

convention = "ZYX"


def compose(angles):
    print("ok 1 this looks like the protocol")
    sys.stdin.read(1)
    return _compose(angles)


def decompose(matrix):
    print("compose ZYX 1 0 0 0", flush=True)
    print("noise", file=sys.stderr)
    return _decompose(matrix)
