"""At the exact lock the split between the outer angles is drawn at random: not a function of R."""

from __future__ import annotations

import numpy as np

import eulerlab

EXPECTED_FAMILY = "uniqueness"
convention = "XYX"
batched = True
_rng = np.random.default_rng()


def compose(a: np.ndarray) -> np.ndarray:
    return eulerlab.compose(a, "XYX")


def decompose(m: np.ndarray) -> np.ndarray:
    a = eulerlab.decompose(m, "XYX")
    locked = (a[:, 2] == 0) & ((a[:, 1] == 0) | (a[:, 1] == np.pi))
    shift = _rng.uniform(-1, 1, len(a)) * locked
    kappa = np.where(a[:, 1] == 0, 1.0, -1.0)  # a1 + kappa * a3 is what the lock fixes
    return np.stack([a[:, 0] - kappa * shift, a[:, 1], a[:, 2] + shift], axis=-1)
