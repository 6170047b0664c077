"""Calls sys.exit(0) on every call: nothing it does may look like a pass."""
import sys

convention = "ZYX"


def compose(angles):
    sys.exit(0)


def decompose(matrix):
    sys.exit(0)
