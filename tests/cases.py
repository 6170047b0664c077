"""Test inputs for the core: the rotation families the accuracy targets speak of, drawn from the
property suites' own cases (:mod:`eulerlab.properties._cases`) with a fixed seed per test."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from eulerlab.conventions import Convention, convention
from eulerlab.properties._cases import MATRIX_CASES

Case = Callable[[Convention, np.random.Generator, int], np.ndarray]


def _matrices(name: str) -> Case:
    case = MATRIX_CASES[name]
    return lambda conv, rng, n: case.build(conv, case.sample(conv, rng, n))


CASES: dict[str, Case] = {
    name: _matrices(name) for name in ("haar", "exact-lock", "near-lock", "near-lock-noise", "boundary")
}


#: (adapter, declared sequence) -> the sequence the library really computes, where its documentation
#: names another one. The adapter declares what the documentation says (and the suite reports the
#: mismatch as a root cause); tests of the adapter's mapping compare against what it really computes.
#: PlayCanvas documents setFromEulerAngles as intrinsic XYZ; its code builds qz qy qx (docs/LIBRARIES.md).
MISLABELLED: dict[tuple[str, str], str] = {("playcanvas", "XYZ"): "xyz", ("playcanvas-quaternion", "XYZ"): "xyz"}


def angles_with_locks(seq: str) -> np.ndarray:
    """(n, 3) radians: uniform over the canonical box, the middle angle at its locks, and the
    boundary values 0, ±pi/2, ±pi in every slot."""
    conv = convention(seq)
    rng = np.random.default_rng(7)
    (lo1, hi1), (lo2, hi2), (lo3, hi3) = conv.ranges
    box = rng.uniform([lo1, lo2, lo3], [hi1, hi2, hi3], (40, 3))
    locked = rng.uniform(-math.pi, math.pi, (2 * len(conv.lock_values), 3))
    locked[:, 1] = np.repeat(conv.lock_values, 2)
    edges = np.array([0.0, math.pi / 2, -math.pi / 2, math.pi, -math.pi])
    boundary = np.stack(np.meshgrid(edges, edges, edges), axis=-1).reshape(-1, 3)
    return np.concatenate([box, locked, boundary])
