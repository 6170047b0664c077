"""The mpmath oracle against independent facts, and the ulp measures."""

from __future__ import annotations

import math

import mpmath
import numpy as np
import pytest

import eulerlab
from eulerlab import oracle
from eulerlab.conventions import SEQUENCES


@pytest.mark.parametrize("seq", SEQUENCES)
def test_oracle_round_trip(seq: str) -> None:
    a = [0.3, 0.9 if seq[0].lower() != seq[2].lower() else 1.1, -2.1]
    exact = oracle.compose_exact(a, seq)
    # orthonormal to the working precision
    with mpmath.workdps(oracle.DEFAULT_DPS):
        for i in range(3):
            for j in range(3):
                dot = mpmath.fsum(exact[k][i] * exact[k][j] for k in range(3))
                assert abs(dot - (i == j)) < mpmath.mpf(10) ** -50
    back = oracle.decompose_exact(np.array([[float(v) for v in row] for row in exact]), seq)
    assert max(abs(float(b) - x) for b, x in zip(back, a)) < 1e-15


def test_oracle_lock_uses_third_angle_zero() -> None:
    m = eulerlab.compose([20.0, 90.0, 30.0], "ZYX", degrees=True)
    a1, a2, a3 = (float(v) for v in oracle.decompose_exact(m, "ZYX"))
    assert a3 == 0.0 and abs(a2 - math.pi / 2) < 1e-15 and abs(a1 - math.radians(-10.0)) < 1e-15


def test_ulp_measures() -> None:
    assert oracle.ulp_error(1.0, mpmath.mpf(1)) == 0
    assert oracle.ulp_error(np.nextafter(1.0, 2), mpmath.mpf(1)) == 1
    assert oracle.ulp_error(0.0, mpmath.mpf(0)) == 0
    m = np.eye(3)
    exact = [[mpmath.mpf(int(i == j)) for j in range(3)] for i in range(3)]
    m[0, 1] = 4 * np.finfo(float).eps
    assert oracle.matrix_error_ulps(m, exact) == pytest.approx(4)


def test_oracle_rejects_bad_input() -> None:
    with pytest.raises(ValueError, match="expected 3 angles"):
        oracle.compose_exact([0.1, 0.2], "ZYX")
    with pytest.raises(ValueError, match="three-axis"):
        oracle.decompose_exact(np.eye(3), "XZ")
