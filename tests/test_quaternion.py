"""Quaternion conversions."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import eulerlab
from eulerlab.conventions import SEQUENCES

from .cases import CASES


@pytest.mark.parametrize("seq", SEQUENCES)
def test_compose_quaternion_matches_matrix_and_scipy(seq: str) -> None:
    a = np.random.default_rng(0).uniform(-3, 3, (500, 3))
    q = eulerlab.compose_quaternion(a, seq)
    np.testing.assert_allclose(eulerlab.quaternion_to_matrix(q), eulerlab.compose(a, seq), atol=3e-15)
    ref = Rotation.from_euler(seq, a).as_quat()
    np.testing.assert_allclose(np.abs(np.sum(q * ref, axis=1)), 1.0, atol=1e-14)
    qf = eulerlab.compose_quaternion(a, seq, scalar_first=True)
    np.testing.assert_array_equal(qf, np.roll(q, 1, axis=-1))


@pytest.mark.parametrize("case", list(CASES))
def test_matrix_quaternion_round_trip(case: str) -> None:
    m = CASES[case](eulerlab.convention("ZYX"), np.random.default_rng(1), 2000)
    q = eulerlab.matrix_to_quaternion(m)
    assert np.all(q[:, 3] >= 0)
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=2e-16 * 4)
    err = np.max(np.abs(eulerlab.quaternion_to_matrix(q) - m))
    assert err < 2e-15, f"quaternion round trip error {err:.3g} [case {case}]"


def test_decompose_quaternion_normalises_and_rejects_zero() -> None:
    q = eulerlab.compose_quaternion([0.1, 0.2, 0.3], "xyz")
    np.testing.assert_allclose(eulerlab.decompose_quaternion(5 * q, "xyz"), [0.1, 0.2, 0.3], atol=1e-15)
    np.testing.assert_allclose(eulerlab.decompose_quaternion(-q, "xyz"), [0.1, 0.2, 0.3], atol=1e-15)
    with pytest.raises(ValueError, match="zero"):
        eulerlab.decompose_quaternion(np.zeros(4), "xyz")
    with pytest.raises(ValueError, match=r"shape \(\.\.\., 4\)"):
        eulerlab.quaternion_to_matrix(np.zeros(3))
