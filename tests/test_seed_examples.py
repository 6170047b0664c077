"""The seed notes' worked examples, and the three mistakes in them that the toolkit must not repeat."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

import eulerlab
from eulerlab import ambiguity
from eulerlab.examples.notes_formula import XZ_MATRIX as NOTES_XZ_MATRIX

ALPHA, BETA = 0.5, 0.2
# Built in degrees so that theta = +-90 is an exact lock (in radians fl(pi/2) is 6e-17 short of
# it, and the angles are then determined by the data: see test_float_half_pi_is_not_a_lock).
A_DEG, B_DEG = math.degrees(ALPHA), math.degrees(BETA)


def s(x: float) -> float:
    return math.sin(x)


def c(x: float) -> float:
    return math.cos(x)


def test_zyx_at_plus_half_pi_depends_on_alpha_minus_beta() -> None:
    m = eulerlab.compose([A_DEG, 90.0, B_DEG], "notes", degrees=True)
    d = ALPHA - BETA
    notes = np.array([[0, s(d), c(d)], [0, c(d), -s(d)], [-1, 0, 0]])
    np.testing.assert_allclose(m, notes, atol=2e-16)
    got = eulerlab.decompose(m, "notes")
    np.testing.assert_allclose(got, [d, math.pi / 2, 0.0], atol=2e-16)  # beta = 0 as the notes
    assert ambiguity.lock_family(got, "notes").fixed == "a1 - a3"


def test_zyx_at_minus_half_pi_and_the_notes_wrong_alpha() -> None:
    m = eulerlab.compose([A_DEG, -90.0, B_DEG], "notes", degrees=True)
    t = ALPHA + BETA
    notes = np.array([[0, -s(t), -c(t)], [0, c(t), -s(t)], [1, 0, 0]])
    np.testing.assert_allclose(m, notes, atol=2e-16)
    got = eulerlab.decompose(m, "notes")
    np.testing.assert_allclose(got, [t, -math.pi / 2, 0.0], atol=2e-16)
    wrong = math.atan2(m[0, 1], m[0, 2])  # the notes' alpha = atan2(r12, r13)
    right = math.atan2(-m[0, 1], -m[0, 2])
    assert abs(right - t) < 1e-15
    err = np.max(np.abs(eulerlab.compose([wrong, -math.pi / 2, 0.0], "notes") - m))
    assert err > 1, f"the notes' formula should give a different rotation at -pi/2 (err {err})"


def test_float_half_pi_is_not_a_lock() -> None:
    """cos(fl(pi/2)) = 6.1e-17: the matrix is that far from the lock and decompose returns the
    angles it was built from, to the last bits, instead of snapping to a split policy."""
    m = eulerlab.compose([ALPHA, math.pi / 2, BETA], "notes")
    np.testing.assert_allclose(eulerlab.decompose(m, "notes"), [ALPHA, math.pi / 2, BETA], atol=1e-15)


def test_the_notes_r12_typo() -> None:
    a, t, b = 0.4, 0.3, -0.7
    r12 = eulerlab.compose([a, t, b], "notes")[0, 1]
    assert abs(r12 - (s(a) * s(t) * c(b) - c(a) * s(b))) < 1e-16
    assert abs(r12 - (s(a) * c(t) * c(b) - c(a) * s(b))) > 0.1  # as printed in the notes


def test_notes_xz_example() -> None:
    with pytest.warns(UserWarning, match="not orthogonal"):
        x, z = eulerlab.decompose(NOTES_XZ_MATRIX, "XZ", degrees=True)
    assert abs(x - 30) < 0.01, f"x = {x}, the notes find 30 deg"
    assert abs(z - 15) < 0.1, f"z = {z}, the notes find ~15 deg"


def test_xz_sign_is_kept_where_acos_loses_it() -> None:
    m = eulerlab.compose([30.0, -15.0], "XZ", degrees=True)
    assert math.degrees(math.acos(m[0, 0])) == pytest.approx(15.0)  # the notes' z = acos(r11)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        np.testing.assert_allclose(eulerlab.decompose(m, "XZ", degrees=True), [30.0, -15.0], atol=1e-12)
