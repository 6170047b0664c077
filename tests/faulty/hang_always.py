"""Hangs on every call (a Python-level sleep: the worker's timer interrupts it)."""
import time

convention = "ZYX"


def compose(angles):
    time.sleep(3600)


def decompose(matrix):
    time.sleep(3600)
