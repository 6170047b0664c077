"""Robustness of compose/decompose: shapes, dtypes, NaN, reflections, non-orthogonal input."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import eulerlab
from eulerlab import so3
from eulerlab.conventions import SEQUENCES


@pytest.fixture
def rotations() -> np.ndarray:
    return so3.random_rotations(64, seed=7)


def test_input_arrays_are_never_modified(rotations: np.ndarray) -> None:
    angles = np.random.default_rng(0).uniform(-3, 3, (64, 3))
    keep_m, keep_a = rotations.copy(), angles.copy()
    bad = rotations.copy()
    bad[3] = -bad[3]
    keep_bad = bad.copy()
    eulerlab.decompose(rotations, "ZYX", reference=angles)
    eulerlab.compose(angles, "zxz", degrees=True)
    eulerlab.decompose(bad, "ZYX", invalid="nan")
    eulerlab.decompose_quaternion(eulerlab.matrix_to_quaternion(rotations), "XYZ")
    for got, kept in ((rotations, keep_m), (angles, keep_a), (bad, keep_bad)):
        assert np.array_equal(got, kept), "an input array was modified"


@pytest.mark.parametrize("shape", [(), (5,), (2, 3), (2, 0)], ids=["single", "batch", "2d-batch", "empty"])
def test_any_batch_shape(shape: tuple[int, ...]) -> None:
    a = np.random.default_rng(1).uniform(-1, 1, (*shape, 3))
    m = eulerlab.compose(a, "ZYX")
    assert m.shape == (*shape, 3, 3)
    back = eulerlab.decompose(m, "ZYX")
    assert back.shape == (*shape, 3)
    np.testing.assert_allclose(back, a, atol=1e-14)


def test_lists_and_ints_are_accepted() -> None:
    m = eulerlab.compose([0, 1, 0], "ZYX")
    assert m.dtype == np.float64
    np.testing.assert_allclose(eulerlab.decompose(m.tolist(), "ZYX"), [0, 1, 0], atol=1e-15)


def test_scalar_angle_for_one_axis_sequence() -> None:
    m = eulerlab.compose(np.float64(0.5), "X")
    np.testing.assert_allclose(eulerlab.decompose(m, "X"), [0.5], atol=1e-16)


def test_degrees_are_exact_at_multiples_of_90() -> None:
    m = eulerlab.compose([90.0, 90.0, -180.0], "ZYX", degrees=True)
    assert set(np.unique(m)) <= {-1.0, 0.0, 1.0}, f"compose in degrees is not exact at 90: {m}"
    np.testing.assert_allclose(eulerlab.decompose(eulerlab.compose([10, 20, 30], "xyz", degrees=True),
                                                  "xyz", degrees=True), [10, 20, 30], atol=1e-12)


@pytest.mark.parametrize("seq", SEQUENCES)
def test_nan_in_nan_out(seq: str, rotations: np.ndarray) -> None:
    m = rotations.copy()
    m[5, 1, 2] = np.nan
    m[9, 0, 0] = np.inf
    a = eulerlab.decompose(m, seq)
    assert np.isnan(a[[5, 9]]).all(), f"non-finite rows gave {a[[5, 9]]}, expected NaN"
    assert np.isfinite(np.delete(a, [5, 9], axis=0)).all(), "finite rows must stay finite"
    assert np.isnan(eulerlab.compose([np.nan, 0, 0], seq)).any()


@pytest.mark.parametrize(
    "make, fragment",
    [(lambda r: -r, "reflection"), (lambda r: r @ np.diag([1, 1, -1]), "reflection"),
     (lambda r: 1.5 * r, "far from orthogonal"), (lambda r: r + 0.1, "far from orthogonal")],
    ids=["minus-R", "mirror", "scaled", "shifted"],
)
def test_non_rotations_raise_naming_the_row(make, fragment: str, rotations: np.ndarray) -> None:
    m = rotations.copy()
    m[17] = make(m[17])
    with pytest.raises(ValueError) as info:
        eulerlab.decompose(m, "ZYX")
    msg = str(info.value)
    assert "matrix[17]" in msg and fragment in msg and "det" in msg, msg


def test_invalid_nan_keeps_the_rest_of_the_batch(rotations: np.ndarray) -> None:
    m = rotations.copy()
    m[2] = -m[2]
    m[40] = 3 * m[40]
    a = eulerlab.decompose(m, "ZXZ", invalid="nan")
    assert np.isnan(a[[2, 40]]).all()
    np.testing.assert_array_equal(np.delete(a, [2, 40], 0), eulerlab.decompose(np.delete(m, [2, 40], 0), "ZXZ"))


@pytest.mark.parametrize("shape", [(3,), (3, 4), (2, 2), (4, 3, 2)], ids=str)
def test_wrong_shape_raises(shape: tuple[int, ...]) -> None:
    with pytest.raises(ValueError, match=r"shape \(\.\.\., 3, 3\)"):
        eulerlab.decompose(np.zeros(shape), "ZYX")


def test_wrong_angle_count_raises() -> None:
    with pytest.raises(ValueError, match=r"angles must have shape \(\.\.\., 3\)"):
        eulerlab.compose([0.1, 0.2], "ZYX")


@pytest.mark.parametrize("value", [np.array([1 + 2j, 0, 0]), np.array(["a", "b", "c"]), [[1, 2], [3]]],
                         ids=["complex", "strings", "ragged"])
def test_bad_dtypes_raise(value: object) -> None:
    with pytest.raises(ValueError, match="angles"):
        eulerlab.compose(value, "ZYX")


@pytest.mark.parametrize("seq", SEQUENCES)
def test_slightly_non_orthogonal_gives_sensible_angles(seq: str, rotations: np.ndarray) -> None:
    noise = 1e-12 * np.random.default_rng(3).standard_normal(rotations.shape)
    a = eulerlab.decompose(rotations + noise, seq)
    assert np.isfinite(a).all()
    err = np.max(np.abs(eulerlab.compose(a, seq) - rotations))
    assert err < 1e-11, f"1e-12 non-orthogonality moved the rotation by {err:.3g} [seq={seq!r}]"


def test_loose_matrices_warn_with_stacklevel() -> None:
    m = so3.random_rotations(1, seed=0)[0] + 1e-4
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        eulerlab.decompose(m, "ZYX")
    assert len(caught) == 1 and "not orthogonal" in str(caught[0].message)
    assert caught[0].filename == __file__, f"warning points at {caught[0].filename}, not the caller"


def test_bad_options_raise() -> None:
    with pytest.raises(ValueError, match="lock must be one of"):
        eulerlab.decompose(np.eye(3), "ZYX", lock="middle")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="invalid must be one of"):
        eulerlab.decompose(np.eye(3), "ZYX", invalid="ignore")  # type: ignore[arg-type]


@pytest.mark.parametrize("seq", ["XZ", "zy", "X"])
def test_rotations_outside_a_short_sequence_warn(seq: str) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # members of the family do not warn
        eulerlab.decompose(eulerlab.compose(np.full(len(seq), 0.4), seq), seq)
    with pytest.warns(UserWarning, match=f"not rotations of the {len(seq)}-axis sequence"):
        eulerlab.decompose(so3.random_rotations(3, seed=1), seq)


CHECK_OPTION_ERRORS = {
    "nan-budget": ({"budget": float("nan")}, "budget .* must be a real number > 0, got nan"),
    "negative-budget": ({"budget": -1.0}, "got -1.0"),
    "zero-sweep": ({"sweep": 0}, "sweep must be an integer >= 1, got 0"),
    "float-sweep": ({"sweep": 1e4}, "sweep must be an integer >= 1, got 10000.0"),
    "zero-min-samples": ({"min_samples": 0}, "min_samples must be an integer >= 1"),
    "negative-shrink": ({"shrink_examples": -1}, "shrink_examples must be an integer >= 0"),
    "negative-seed": ({"seed": -5}, "seed must be None, an integer >= 0"),
    "zero-timeout": ({"timeout": 0.0}, "timeout .* must be a real number > 0, got 0.0"),
}


@pytest.mark.parametrize(("kwargs", "message"), CHECK_OPTION_ERRORS.values(), ids=CHECK_OPTION_ERRORS.keys())
def test_check_options_refuse_values_that_would_run_silently_wrong(kwargs: dict, message: str) -> None:
    from eulerlab.properties import CheckOptions

    with pytest.raises(ValueError, match=message):
        CheckOptions(**kwargs)
