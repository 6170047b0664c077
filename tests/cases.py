"""Test inputs for the core: the rotation families the accuracy targets speak of, drawn from the
property suites' own cases (:mod:`eulerlab.properties._cases`) with a fixed seed per test."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from eulerlab.conventions import Convention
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
