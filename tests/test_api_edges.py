# mypy: disable-error-code="arg-type,list-item"
# (the cases pass wrongly typed arguments on purpose)
"""The public API's edges (issue 11, part 5): every bad input gets the right answer or one ValueError
that names the value; huge and tiny finite values neither overflow into NaN nor warn."""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

import eulerlab
from eulerlab import ambiguity, so3
from eulerlab.cli import main
from eulerlab.fitting import fit, fit_series, global_search, posterior, search

R = so3.random_rotations(1, seed=11)[0]
SERIES = so3.random_rotations(5, seed=12)

# (id, call, fragments the message must hold: the argument's name and the bad value)
REFUSED: list[tuple[str, Callable[[], Any], tuple[str, ...]]] = [
    # complex / object / text input, everywhere an array is taken
    ("decompose-complex", lambda: eulerlab.decompose(R.astype(complex), "ZYX"), ("matrix", "complex128", ".real")),
    ("compose-object", lambda: eulerlab.compose(np.array([0.1, None, 0.2], dtype=object), "ZYX"), ("angles", "object")),
    ("m2q-strings", lambda: eulerlab.matrix_to_quaternion(R.astype(str)), ("matrix", "<U")),
    ("q2m-complex", lambda: eulerlab.quaternion_to_matrix(np.array([0, 0, 0, 1j])), ("quaternion", "complex")),
    ("wrap-complex", lambda: ambiguity.wrap(np.array([1j])), ("x", "complex")),
    ("identifiable-sign-complex", lambda: ambiguity.identifiable_sign(np.array([1 + 1j]), "ZYX"),
     ("middle", "complex")),
    ("fit-complex", lambda: fit(R.astype(complex), "ZYX"), ("matrices", "complex")),
    ("fit-numeric-strings", lambda: fit(R.astype(str), "ZYX"), ("matrices", "<U")),
    ("posterior-complex", lambda: posterior(R.astype(complex), "ZYX", sigma=0.1), ("matrix", "complex")),
    ("series-complex", lambda: fit_series(SERIES.astype(complex), "ZYX"), ("matrices", "complex")),
    # tolerances: negative, NaN, inf, complex, text, bool
    ("decompose-tol-negative", lambda: eulerlab.decompose(R, "ZYX", tol=-1), ("tol", "-1")),
    ("decompose-tol-nan", lambda: eulerlab.decompose(R, "ZYX", tol=math.nan), ("tol", "nan")),
    ("decompose-tol-inf", lambda: eulerlab.decompose(R, "ZYX", tol=math.inf), ("tol", "inf")),
    ("decompose-tol-complex", lambda: eulerlab.decompose(R, "ZYX", tol=1j), ("tol", "1j")),  # type: ignore[arg-type]
    ("decompose-tol-bool", lambda: eulerlab.decompose(R, "ZYX", tol=True), ("tol", "True")),
    ("m2q-tol-nan", lambda: eulerlab.matrix_to_quaternion(R, tol=math.nan), ("tol", "nan")),
    ("log-tol-negative", lambda: so3.log(R, tol=-0.5), ("tol", "-0.5")),
    ("fit-tol-zero", lambda: fit(R, "ZYX", tol=0.0), ("tol", "0.0", "> 0")),
    ("fit-tol-nan", lambda: fit(R, "ZYX", tol=math.nan), ("tol", "nan")),
    ("search-tol-negative", lambda: search(R, "ZYX", tol=-1e-9), ("tol", "-1e-09")),
    ("nearest-lock-tol-text", lambda: ambiguity.nearest([0, 1, 0], "ZYX", [0, 0, 0], lock_tol="0"),
     ("lock_tol", "'0'")),
    ("nearest-lock-tol-nan", lambda: ambiguity.nearest([0, 1, 0], "ZYX", [0, 0, 0], lock_tol=math.nan),
     ("lock_tol", "nan")),
    # shapes
    ("fit-2x2-batch", lambda: fit(np.broadcast_to(R, (2, 2, 3, 3)), "ZYX"), ("(2, 2, 3, 3)", "reshape", "(n, 3, 3)")),
    ("fit-3x4", lambda: fit(np.zeros((3, 4)), "ZYX"), ("matrices", "(3, 4)")),
    ("series-single-matrix", lambda: fit_series(R, "ZYX"), ("matrices", "(3, 3)")),
    ("series-2x2-batch", lambda: fit_series(np.broadcast_to(R, (2, 2, 3, 3)), "ZYX"), ("(2, 2, 3, 3)",)),
    ("search-batch", lambda: search(SERIES, "ZYX"), ("one (3, 3) matrix", "(5, 3, 3)")),
    ("posterior-batch", lambda: posterior(SERIES, "ZYX", sigma=0.1), ("one (3, 3) matrix", "(5, 3, 3)")),
    ("reference-wrong-batch", lambda: eulerlab.decompose(SERIES, "ZYX", reference=np.zeros((2, 3))),
     ("reference", "(2, 3)", "(5, 3)")),
    ("geodesic-unbroadcastable", lambda: so3.geodesic_distance(SERIES, SERIES[:2]), ("(5, 3, 3)", "(2, 3, 3)")),
    # timestamps
    ("timestamps-too-short", lambda: fit_series(SERIES, "ZYX", timestamps=[0.0, 1.0]), ("timestamps", "5", "(2,)")),
    ("timestamps-too-long", lambda: fit_series(SERIES, "ZYX", timestamps=np.arange(7.0)), ("timestamps", "5", "(7,)")),
    ("timestamps-nan", lambda: fit_series(SERIES, "ZYX", timestamps=[0, 1, math.nan, 3, 4]), ("timestamps[2]", "nan")),
    ("timestamps-text", lambda: fit_series(SERIES, "ZYX", timestamps="01234"), ("timestamps", "'01234'")),
    # smooth
    ("smooth-text", lambda: fit_series(SERIES, "ZYX", smooth="3"), ("smooth", "'3'")),
    ("smooth-float", lambda: fit_series(SERIES, "ZYX", smooth=2.5), ("smooth", "2.5")),
    ("smooth-integral-float", lambda: fit_series(SERIES, "ZYX", smooth=3.0), ("smooth", "3.0")),
    ("smooth-bool", lambda: fit_series(SERIES, "ZYX", smooth=True), ("smooth", "True")),
    ("smooth-zero", lambda: fit_series(SERIES, "ZYX", smooth=0), ("smooth", "0")),
    ("smooth-negative", lambda: fit_series(SERIES, "ZYX", smooth=-3), ("smooth", "-3")),
    ("smooth-even", lambda: fit_series(SERIES, "ZYX", smooth=4), ("smooth", "4", "odd", "use 3 or 5")),
    # posterior / search on what fit flags
    ("posterior-reflection", lambda: posterior(-R, "ZYX", sigma=0.1), ("posterior", "reflection")),
    ("posterior-zero-matrix", lambda: posterior(np.zeros((3, 3)), "ZYX", sigma=0.1),
     ("posterior", "far from a rotation")),
    ("posterior-nan-matrix", lambda: posterior(np.full((3, 3), math.nan), "ZYX", sigma=0.1),
     ("posterior", "non-finite")),
    ("posterior-1e200", lambda: posterior(1e200 * R, "ZYX", sigma=0.1), ("posterior", "far from a rotation")),
    ("search-reflection", lambda: search(-np.eye(3), "ZYX"), ("search", "reflection")),
    ("search-zero-matrix", lambda: search(np.zeros((3, 3)), "ZYX"), ("search", "far from a rotation")),
    ("global-search-reflection", lambda: global_search(R @ np.diag([1, 1, -1]), "ZYX", n_starts=2),
     ("global_search", "reflection")),
    ("global-search-nan", lambda: global_search(np.full((3, 3), math.nan), "ZYX", n_starts=2),
     ("global_search", "non-finite")),
    # counts
    ("posterior-n-samples-zero", lambda: posterior(R, "ZYX", sigma=0.1, n_samples=0), ("n_samples", "0")),
    ("posterior-n-samples-negative", lambda: posterior(R, "ZYX", sigma=0.1, n_samples=-5), ("n_samples", "-5")),
    ("posterior-n-samples-float", lambda: posterior(R, "ZYX", sigma=0.1, n_samples=100.0), ("n_samples", "100.0")),
    ("posterior-n-walkers-3", lambda: posterior(R, "ZYX", sigma=0.1, n_walkers=3), ("n_walkers", "3", ">= 6")),
    ("posterior-burn-negative", lambda: posterior(R, "ZYX", sigma=0.1, burn=-1), ("burn", "-1")),
    ("posterior-seed-text", lambda: posterior(R, "ZYX", sigma=0.1, seed="x"), ("seed", "'x'")),
    ("posterior-sigma-bool", lambda: posterior(R, "ZYX", sigma=True), ("sigma", "True")),
    ("global-search-n-starts-zero", lambda: global_search(R, "ZYX", n_starts=0), ("n_starts", "0")),
    ("global-search-n-starts-negative", lambda: global_search(R, "ZYX", n_starts=-2), ("n_starts", "-2")),
    ("global-search-n-starts-float", lambda: global_search(R, "ZYX", n_starts=2.5), ("n_starts", "2.5")),
    ("fit-max-steps-zero", lambda: fit(R, "ZYX", max_steps=0), ("max_steps", "0")),
    ("random-rotations-negative", lambda: so3.random_rotations(-1), ("n", "-1")),
    ("random-rotations-float", lambda: so3.random_rotations(2.5), ("n", "2.5")),
    ("random-rotations-seed-text", lambda: so3.random_rotations(2, seed="x"), ("seed", "'x'")),
    ("random-rotations-int-dtype", lambda: so3.random_rotations(2, dtype=int), ("dtype", "int")),
    # flags, choices, sigma, bounds, constraints
    ("compose-degrees-text", lambda: eulerlab.compose([90, 0, 0], "ZYX", degrees="yes"), ("degrees", "'yes'")),
    ("q2m-scalar-first-none", lambda: eulerlab.quaternion_to_matrix([0, 0, 0, 1], scalar_first=None),
     ("scalar_first", "None")),
    ("m2q-invalid-choice", lambda: eulerlab.matrix_to_quaternion(R, invalid="ignore"), ("invalid", "'ignore'")),
    ("fit-sigma-bool", lambda: fit(R, "ZYX", sigma=True), ("sigma", "True")),
    ("fit-sigma-wrong-count", lambda: fit(SERIES, "ZYX", sigma=[0.1, 0.2]), ("sigma", "(2,)", "(5)")),
    ("search-bounds-text", lambda: search(R, "ZYX", bounds="abc"), ("bounds", "'abc'")),
    ("search-bounds-triple", lambda: search(R, "ZYX", bounds=[(0, 1, 2)] * 3), ("bounds[0]", "(0, 1, 2)")),
    ("search-bounds-infinite", lambda: search(R, "ZYX", bounds=[(-1, 1), (-math.inf, 1), (-1, 1)]),
     ("bounds[1][0]", "-inf")),
    ("search-constraints-none", lambda: search(R, "ZYX", constraints=None), ("constraints", "None")),
    ("search-constraint-not-callable", lambda: search(R, "ZYX", constraints=[1.0]), ("constraints[0]", "1.0")),
    # quaternions and matrices that are not rotations
    ("q2m-zero", lambda: eulerlab.quaternion_to_matrix(np.zeros((2, 4))), ("quaternion[0]", "zero")),
    ("decompose-quaternion-zero-row", lambda: eulerlab.decompose_quaternion(np.array([[0, 0, 0, 1.0], [0, 0, 0, 0]]),
                                                                            "ZYX"), ("quaternion[1]", "zero")),
    ("m2q-minus-identity", lambda: eulerlab.matrix_to_quaternion(-np.eye(3)), ("reflection", "det = -1")),
    ("m2q-zero-matrix", lambda: eulerlab.matrix_to_quaternion(np.zeros((3, 3))), ("far from orthogonal",)),
    ("decompose-1e200", lambda: eulerlab.decompose(1e200 * R, "ZYX"), ("far from orthogonal", "too large")),
    ("decompose-1e-200", lambda: eulerlab.decompose(1e-200 * R, "ZYX"), ("far from orthogonal",)),
    ("log-reflection-row", lambda: so3.log(np.stack([R, -R])), ("matrix[1]", "reflection")),
    ("log-zero-matrix", lambda: so3.log(np.zeros((3, 3))), ("far from orthogonal",)),
    ("geodesic-reflection", lambda: so3.geodesic_distance(R, -R), ("r2", "reflection")),
    ("lock-distance-matrix-zero", lambda: ambiguity.lock_distance_matrix(np.zeros((3, 3)), "ZYX"),
     ("far from orthogonal",)),
    ("exp-beyond-float-range", lambda: so3.exp(np.array([1.7e308, 1.7e308, 0.0])), ("w row 0", "1.7e+308")),
]


@pytest.mark.parametrize("call, fragments", [c[1:] for c in REFUSED], ids=[c[0] for c in REFUSED])
def test_bad_input_is_one_value_error_naming_it(call: Callable[[], Any], fragments: tuple[str, ...]) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a warning on the way to the error is a defect too
        with pytest.raises(ValueError) as info:
            call()
    msg = str(info.value)
    missing = [f for f in fragments if f not in msg]
    assert not missing, f"the message should name {missing}, got {msg!r}"


def _no_warnings(call: Callable[[], Any]) -> Any:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        return call()


@pytest.mark.parametrize("scale", [1e-300, 1e-170, 1e170, 1e300], ids=lambda s: f"norm-{s:g}")
@pytest.mark.parametrize("scalar_first", [False, True], ids=["xyzw", "wxyz"])
def test_quaternions_of_any_norm_give_the_unit_quaternions_matrix(scale: float, scalar_first: bool) -> None:
    q = np.random.default_rng(2).standard_normal((50, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    want = eulerlab.quaternion_to_matrix(q, scalar_first=scalar_first)
    got = _no_warnings(lambda: eulerlab.quaternion_to_matrix(q * scale, scalar_first=scalar_first))
    err = float(np.max(np.abs(got - want)))
    assert err <= 4 * np.finfo(float).eps, \
        f"quaternion_to_matrix(q * {scale:g}) is {err:.3g} from the unit quaternion's matrix"


PI_ROTATIONS = {
    "about-x": (np.diag([1.0, -1.0, -1.0]), [1.0, 0.0, 0.0, 0.0]),
    "about-y": (np.diag([-1.0, 1.0, -1.0]), [0.0, 1.0, 0.0, 0.0]),
    "about-z": (np.diag([-1.0, -1.0, 1.0]), [0.0, 0.0, 1.0, 0.0]),
    # 2 n n^T - I for n = (0.6, 0.8, 0): entries exact in binary up to one rounding each
    "about-(0.6,0.8,0)": (2 * np.outer([0.6, 0.8, 0.0], [0.6, 0.8, 0.0]) - np.eye(3), [0.6, 0.8, 0.0, 0.0]),
}


@pytest.mark.parametrize("m, want", PI_ROTATIONS.values(), ids=PI_ROTATIONS.keys())
def test_matrix_to_quaternion_is_exact_at_pi(m: np.ndarray, want: list[float]) -> None:
    q = eulerlab.matrix_to_quaternion(m)
    assert q[3] == 0.0, f"a rotation by pi has w = 0 exactly, got q = {q.tolist()}"
    err = float(np.max(np.abs(q - want)))
    assert err <= 2.3e-16, f"matrix_to_quaternion gave {q.tolist()}, expected {want} (error {err:.3g})"


@pytest.mark.parametrize("func", ["decompose", "matrix_to_quaternion", "log", "lock_distance_matrix"])
def test_non_rotations_give_nan_with_invalid_nan(func: str) -> None:
    m = np.stack([R, -np.eye(3), np.zeros((3, 3)), 1e200 * R, R])
    calls = {
        "decompose": lambda: eulerlab.decompose(m, "ZYX", invalid="nan"),
        "matrix_to_quaternion": lambda: eulerlab.matrix_to_quaternion(m, invalid="nan"),
        "log": lambda: so3.log(m, invalid="nan"),
        "lock_distance_matrix": lambda: ambiguity.lock_distance_matrix(m, "ZYX", invalid="nan"),
    }
    out = np.asarray(_no_warnings(calls[func])).reshape(5, -1)
    assert np.isnan(out[1:4]).all(), f"{func}: rows -I, 0, 1e200 R should be NaN, got {out[1:4].tolist()}"
    assert np.isfinite(out[[0, 4]]).all(), f"{func}: the rotations should stay finite, got {out[[0, 4]].tolist()}"


@pytest.mark.parametrize("scale", [1e200, 1e-200, 1e308], ids=lambda s: f"{s:g}R")
def test_project_is_scale_invariant(scale: float) -> None:
    got = _no_warnings(lambda: so3.project(scale * R))
    err = float(np.max(np.abs(got - R)))
    assert err <= 1e-15, f"project({scale:g} R) is {err:.3g} from R"


@pytest.mark.parametrize("angle", [1e20, 1e160, 1e200, 1e300], ids=lambda a: f"{a:g}-rad")
def test_exp_of_huge_rotation_vectors(angle: float) -> None:
    got = _no_warnings(lambda: so3.exp(np.array([0.0, angle, 0.0])))
    want = eulerlab.compose([angle], "Y")  # sin / cos reduce the angle exactly
    err = float(np.max(np.abs(got - want)))
    assert err <= 1e-15, f"exp of a {angle:g} rad rotation about y is {err:.3g} from R_y({angle:g})"


@pytest.mark.parametrize("seq", ["ZYX", "XZ"])
@pytest.mark.parametrize("scale", [1e200, -1e200, 1e-200], ids=lambda s: f"{s:g}R")
def test_fit_flags_huge_and_tiny_matrices_without_warnings(seq: str, scale: float) -> None:
    res = _no_warnings(lambda: fit(np.stack([R, scale * R]), seq, sigma=0.01))
    want = "reflection" if scale < 0 else "far from a rotation"
    assert res.status[0] == "ok" and res.status[1].startswith(want), f"status {res.status.tolist()}, expected {want}"
    assert np.isfinite(res.angles[0]).all() and np.isnan(res.angles[1]).all()


def test_batches_of_any_shape_are_decomposed() -> None:
    m = np.broadcast_to(R, (2, 2, 3, 3))
    a = eulerlab.decompose(m, "ZYX")
    assert a.shape == (2, 2, 3), f"decompose takes (..., 3, 3): got shape {a.shape} for (2, 2, 3, 3)"
    np.testing.assert_array_equal(a[1, 0], eulerlab.decompose(R, "ZYX"))


@pytest.mark.parametrize("bad", ["nan", "reflection", "zero", "huge"])
def test_fit_series_smooth_flags_a_bad_row_and_keeps_it_out_of_the_windows(bad: str) -> None:
    rng = np.random.default_rng(4)
    truth = eulerlab.compose(np.column_stack([np.linspace(0, 0.6, 9), np.full(9, 0.3), np.linspace(0, -0.4, 9)]), "ZYX")
    m = truth + 0.003 * rng.standard_normal(truth.shape)
    m[4] = {"nan": np.full((3, 3), np.nan), "reflection": -m[4], "zero": np.zeros((3, 3)), "huge": 1e200 * m[4]}[bad]
    keep = m.copy()
    s = _no_warnings(lambda: fit_series(m, "ZYX", smooth=3, sigma=0.003))
    np.testing.assert_array_equal(m, keep, err_msg="fit_series modified its input")
    assert s.fit.status[4] != "ok" and np.isnan(s.angles[4]).all(), \
        f"the bad row 4 should be flagged with NaN angles, got status {s.fit.status[4]!r}, angles {s.angles[4]}"
    want_reason = {"nan": "non-finite", "reflection": "reflection", "zero": "far", "huge": "far"}[bad]
    assert s.fit.status[4].startswith(want_reason), f"row 4's status {s.fit.status[4]!r}, expected {want_reason}"
    for row, window in ((3, [2, 3]), (5, [5, 6])):  # their windows without row 4
        want = eulerlab.decompose(so3.project(m[window].sum(axis=0)), "ZYX")
        err = float(np.max(np.abs(s.fit.angles[row] - want)))
        assert err <= 1e-9, f"row {row} was fitted to a window holding the bad row: {err:.3g} from the fit without it"
        assert s.fit.sigma[row] == pytest.approx(0.003 / math.sqrt(2), rel=1e-12), \
            f"row {row}'s sigma should be 0.003 / sqrt(2 good samples), got {s.fit.sigma[row]}"


def test_posterior_accepts_numpy_scalars() -> None:
    res = posterior(R, "ZYX", sigma=np.float32(0.05), n_samples=np.int64(64), n_walkers=np.int32(8), burn=0, seed=1,
                    target_ess=np.float32(0), max_seconds=np.int64(30))
    assert res.samples.shape == (64, 3), f"expected 64 samples, got {res.samples.shape}"


@pytest.mark.parametrize("value", ["nan", "inf", "-inf"])
def test_explore_refuses_a_non_finite_middle_angle(value: str, tmp_path: Any,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["explore", "--seq", "ZYX", f"--middle={value}", "--plot", str(tmp_path / "x.png")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--middle" in err[0] and value in err[0], \
        f"expected one line naming --middle {value}, got {err}"


def test_jax_complex_input_is_refused() -> None:
    jnp = pytest.importorskip("jax.numpy")
    with pytest.raises(ValueError, match="angles.*complex"):
        eulerlab.compose(jnp.array([1j, 0, 0]), "ZYX")
    with pytest.raises(ValueError, match="matrix.*complex"):
        so3.log(jnp.eye(3, dtype=jnp.complex64))
