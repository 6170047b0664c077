"""The notes' two-axis example: R = Rx(x) Rz(z), with z = acos(r11): the sign of z is lost."""

from __future__ import annotations

import math

import numpy as np

import eulerlab

EXPECTED_FAMILY = "round-trip"
convention = "XZ"
batched = False


def compose(a: np.ndarray) -> np.ndarray:
    return eulerlab.compose(a, "XZ")


def decompose(m: np.ndarray) -> np.ndarray:
    x = math.atan2(-m[1, 2], m[2, 2])
    z = math.acos(max(-1.0, min(1.0, m[0, 0])))
    return np.array([x, z])
