"""Parsing, kinds, locks, ranges, counterparts and presets."""

from __future__ import annotations

import math

import numpy as np
import pytest

import eulerlab
from eulerlab.conventions import PRESETS, PROPER_EULER, SEQUENCES, TAIT_BRYAN, convention


def _rot(axis: str, t: float) -> np.ndarray:
    c, s = math.cos(t), math.sin(t)
    return {
        "x": np.array([[1, 0, 0], [0, c, -s], [0, s, c]]),
        "y": np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
        "z": np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]),
    }[axis]


def test_there_are_24_three_axis_sequences() -> None:
    assert len(set(SEQUENCES)) == 24, f"expected 24 distinct sequences, got {len(set(SEQUENCES))}"
    assert len(TAIT_BRYAN) == len(PROPER_EULER) == 6


@pytest.mark.parametrize("seq", SEQUENCES)
def test_kind_locks_and_ranges(seq: str) -> None:
    c = convention(seq)
    assert c.intrinsic == seq.isupper()
    if seq[0].lower() == seq[2].lower():
        assert c.kind == "proper" and c.lock_values == (0.0, math.pi)
        assert c.ranges[1] == (0.0, math.pi)
    else:
        assert c.kind == "tait-bryan" and c.lock_values == (-math.pi / 2, math.pi / 2)
        assert c.ranges[1] == (-math.pi / 2, math.pi / 2)


@pytest.mark.parametrize("seq", SEQUENCES)
def test_matches_the_product_definition(seq: str) -> None:
    """intrinsic "ABC": R = R_A(a1) R_B(a2) R_C(a3); extrinsic "abc": R = R_c(a3) R_b(a2) R_a(a1)."""
    a = (0.3, -0.7, 1.9)
    mats = [_rot(ax.lower(), t) for ax, t in zip(seq, a)]
    expected = mats[0] @ mats[1] @ mats[2] if seq.isupper() else mats[2] @ mats[1] @ mats[0]
    got = eulerlab.compose(a, seq)
    assert np.allclose(got, expected, atol=1e-15), f"compose({a}, {seq!r}) = {got}, but should be {expected}"


@pytest.mark.parametrize("seq", SEQUENCES + ("XZ", "zy", "X"))
def test_counterpart_reverses_the_angles(seq: str) -> None:
    c = convention(seq)
    a = np.random.default_rng(0).uniform(-3, 3, (50, c.n_axes))
    other = c.counterpart
    assert other.intrinsic != c.intrinsic and other.counterpart == c
    np.testing.assert_allclose(eulerlab.compose(a, c), eulerlab.compose(a[:, ::-1], other), atol=2e-15)


def test_notes_preset_is_rz_ry_rx() -> None:
    alpha, theta, beta = 0.4, -0.3, 1.2
    expected = _rot("z", beta) @ _rot("y", theta) @ _rot("x", alpha)
    got = eulerlab.compose([alpha, theta, beta], "notes")
    assert convention("notes").seq == "xyz"
    np.testing.assert_allclose(got, expected, atol=1e-15)
    np.testing.assert_allclose(got, eulerlab.compose([beta, theta, alpha], "ZYX"), atol=1e-15)


def test_aerospace_preset_is_yaw_pitch_roll() -> None:
    yaw, pitch, roll = 0.9, 0.2, -0.4
    expected = _rot("z", yaw) @ _rot("y", pitch) @ _rot("x", roll)
    np.testing.assert_allclose(eulerlab.compose([yaw, pitch, roll], "aerospace"), expected, atol=1e-15)
    assert set(PRESETS) >= {"notes", "aerospace", "yaw-pitch-roll"}


@pytest.mark.parametrize(
    "bad, fragment",
    [("XXY", "repeats"), ("xYz", "mixes"), ("abc", "unknown axis"), ("", "0 axes"),
     ("XYZX", "4 axes"), ("XX", "repeats"), ("X Y", "unknown axis")],
    ids=["repeat", "mixed-case", "letters", "empty", "four-axes", "two-same", "space"],
)
def test_bad_strings_raise_naming_the_string(bad: str, fragment: str) -> None:
    with pytest.raises(ValueError) as info:
        convention(bad)
    msg = str(info.value)
    assert repr(bad) in msg and fragment in msg and "expected" in msg, msg


def test_non_string_raises() -> None:
    with pytest.raises(ValueError, match="must be a string"):
        convention(3)  # type: ignore[arg-type]


@pytest.mark.parametrize("seq, meant", [
    pytest.param("ZYx", "did you mean 'ZYX' or 'zyx'", id="mixed-case"),
    pytest.param("ZYQ", "'ZYX'", id="one-wrong-axis"),
    pytest.param("aerospce", "did you mean 'aerospace'?", id="preset-typo"),
])
def test_a_mistyped_sequence_gets_the_closest_names(seq: str, meant: str) -> None:
    with pytest.raises(ValueError, match="invalid Euler sequence") as raised:
        convention(seq)
    assert meant in str(raised.value), f"{seq!r}: expected {meant!r} in the error, got {raised.value}"


def test_a_sequence_nothing_is_close_to_gets_no_guess() -> None:
    with pytest.raises(ValueError, match="invalid Euler sequence") as raised:
        convention("abc")
    assert "did you mean" not in str(raised.value), f"no sequence is close to 'abc', got {raised.value}"
