"""The public Hypothesis strategies: valid draws, weighting toward the lock, shrinking to it."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import find, given, settings
from hypothesis import strategies as st
from hypothesis.errors import InvalidArgument

import eulerlab
from eulerlab import ambiguity
from eulerlab.properties import strategies as els

QUIET = settings(database=None, max_examples=200, deadline=None)


@given(els.rotations())
def test_rotations_are_rotations(m: np.ndarray) -> None:
    # quaternion-to-matrix rounding plus that of m @ m.T: a few ulps
    assert np.max(np.abs(m @ m.T - np.eye(3))) < 4e-15 and np.linalg.det(m) > 0


@pytest.mark.parametrize("seq", ["ZYX", "xzx"])
def test_lock_and_near_lock_angles(seq: str) -> None:
    @given(els.lock_angles(seq), els.near_lock_angles(seq))
    def inner(locked: np.ndarray, near: np.ndarray) -> None:
        assert ambiguity.lock_distance(locked, seq) == 0
        assert ambiguity.lock_distance(near, seq) <= 1e-2 + 1e-15

    inner()


@pytest.mark.parametrize("seq", ["ZYX", "XYX"])
def test_near_lock_matrices_are_near_the_lock(seq: str) -> None:
    @given(els.near_lock_matrices(seq), els.exact_lock_matrices(seq))
    def inner(near: np.ndarray, locked: np.ndarray) -> None:
        assert ambiguity.lock_distance_matrix(near, seq) <= 2e-2
        assert ambiguity.lock_distance_matrix(locked, seq) == 0
        assert np.max(np.abs(near @ near.T - np.eye(3))) < 1e-14

    inner()


def test_shrinks_toward_the_exact_lock() -> None:
    found = find(els.near_lock_angles("ZYX"), lambda a: True, settings=QUIET)
    assert ambiguity.lock_distance(found, "ZYX") == 0 and found[0] == 0 and found[2] == 0, found
    weighted = find(els.angles("ZYX"), lambda a: True, settings=QUIET)
    assert abs(abs(weighted[1]) - math.pi / 2) == 0, f"angles() should shrink to a lock, got {weighted}"


def test_angles_hit_the_lock_often() -> None:
    draws: list[float] = []

    @QUIET
    @given(els.angles("zyx"))
    def collect(a: np.ndarray) -> None:
        draws.append(float(ambiguity.lock_distance(a, "zyx")))

    collect()
    near = np.mean(np.array(draws) <= 1e-2)
    assert near > 0.3, f"only {near:.0%} of draws near the lock; plain floats(-pi, pi) give ~0.6%"


@given(els.angles(st.sampled_from(["ZYX", "XZ", "zxz"])))
def test_seq_may_be_a_strategy(a: np.ndarray) -> None:
    assert a.shape in ((3,), (2,))


@given(els.bad_matrices())
def test_bad_matrices_are_rejected_by_eulerlab(m: np.ndarray) -> None:
    out = eulerlab.decompose(m, "ZYX", invalid="nan")
    assert np.isnan(out).all(), f"decompose accepted a non-rotation {m.tolist()} -> {out}"


@given(els.non_orthogonal_matrices(scale=1e-10))
def test_non_orthogonal_matrices(m: np.ndarray) -> None:
    dev = np.max(np.abs(m @ m.T - np.eye(3)))
    assert 0 < dev < 1e-8


@pytest.mark.parametrize("call", [lambda: els.lock_angles("XXY"), lambda: els.near_lock_matrices("XZ"),
                                  lambda: els.non_orthogonal_matrices(scale=-1.0)],
                         ids=["bad-seq", "no-lock", "negative-scale"])
def test_invalid_arguments_name_the_value(call) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(InvalidArgument, match=r"=\S"):
        call().example()
