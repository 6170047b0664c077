"""fit_vectors: Wahba's problem against scipy's align_vectors, Shuster's covariance against the
observed spread (away from, near and at the lock), degenerate sets, and bad input."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import eulerlab
from eulerlab import ambiguity
from eulerlab.fitting import fit, fit_vectors

SEQS = ["ZYX", "xyz", "ZXZ", "yxy"]


def _observations(rot: np.ndarray, k: int, sigma: float, rng: np.random.Generator,
                  weights: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Unit body directions with isotropic noise (sd sigma / sqrt(w) per component) and their exact
    world directions reference = R @ body_true."""
    n = len(rot)
    true = rng.normal(size=(n, k, 3))
    true /= np.linalg.norm(true, axis=2, keepdims=True)
    reference = np.einsum("nij,nkj->nki", rot, true)
    sd = sigma / np.sqrt(np.ones(k) if weights is None else weights)
    return true + sd[None, :, None] * rng.normal(size=true.shape), reference


@pytest.mark.parametrize("k", [2, 3, 7])
@pytest.mark.parametrize("seq", SEQS)
def test_agrees_with_scipy_align_vectors(seq: str, k: int) -> None:
    rng = np.random.default_rng(k)
    rot = Rotation.random(40, random_state=k).as_matrix()
    w = rng.uniform(0.2, 3.0, k)
    body, reference = _observations(rot, k, 0.02, rng, w)
    res = fit_vectors(body, reference, seq, weights=w)
    unit = body / np.linalg.norm(body, axis=2, keepdims=True)  # fit_vectors takes directions
    for i in range(len(rot)):
        theirs, _ = Rotation.align_vectors(reference[i], unit[i], weights=w)
        diff = float(np.max(np.abs(theirs.as_matrix() - res.rotation[i])))
        assert diff <= 1e-12, f"row {i}: |R - scipy's align_vectors| = {diff:.3g} > 1e-12 [{seq}, k={k}]"
    want = eulerlab.decompose(res.rotation, seq)
    assert np.array_equal(res.angles, want), f"the angles are not decompose(rotation) [{seq}]"


def _z(res, truth: np.ndarray, seq: str) -> tuple[np.ndarray, np.ndarray]:
    err = ambiguity.wrap(res.angles - truth)
    kappa = res.kappa
    comb_err = ambiguity.wrap(res.combination - (truth[:, 0] + kappa * truth[:, 2]))
    return err / res.stderr, comb_err / res.combination_stderr


@pytest.mark.parametrize("seq", ["ZYX", "ZXZ"])
def test_standard_errors_match_the_observed_spread(seq: str) -> None:
    rng = np.random.default_rng(5)
    n, sigma, w = 20_000, 1e-3, np.array([1.0, 4.0, 0.25])
    truth = ambiguity.canonicalize(rng.uniform(-3, 3, (n, 3)), seq)
    body, reference = _observations(eulerlab.compose(truth, seq), 3, sigma, rng, w)
    res = fit_vectors(body, reference, seq, sigma=sigma, weights=w)
    z, zc = _z(res, truth, seq)
    for name, values in (("a1", z[:, 0]), ("a2", z[:, 1]), ("a3", z[:, 2]), ("a1 + kappa a3", zc)):
        sd = float(np.std(values))
        assert 0.96 <= sd <= 1.04, f"(error / stderr) of {name} has sd {sd:.3f}, expected 1 +- 0.04 [{seq}]"
    est = fit_vectors(body, reference, seq, weights=w)  # sigma estimated from the residuals
    ratio = float(np.mean(est.sigma**2)) / sigma**2
    assert 0.97 <= ratio <= 1.03, f"mean estimated sigma^2 / sigma^2 = {ratio:.3f}, expected 1 (2k - 3 = 3 dof)"


def test_shuster_covariance_whitens_the_attitude_error() -> None:
    """cov_tangent is the covariance of w with R_hat = R_true exp(hat(w)) (sensor frame): the
    error whitened by it has unit variance in every direction."""
    rng = np.random.default_rng(11)
    n, sigma, w = 20_000, 1e-3, np.array([1.0, 4.0, 0.25])
    rot = Rotation.random(n, random_state=11).as_matrix()
    body, reference = _observations(rot, 3, sigma, rng, w)
    res = fit_vectors(body, reference, "ZYX", sigma=sigma, weights=w)
    err = eulerlab.so3.log(np.swapaxes(rot, 1, 2) @ res.rotation)
    whiten = np.linalg.cholesky(np.linalg.inv(res.cov_tangent))
    sd = np.std(np.einsum("nji,nj->ni", whiten, err), axis=0)
    assert np.all((sd > 0.96) & (sd < 1.04)), f"whitened attitude error sd {sd}, expected 1 in each direction"


@pytest.mark.parametrize("offset", [0.0, 1e-9, 1e-3], ids=["at-lock", "1e-9-from-lock", "1e-3-from-lock"])
def test_at_and_near_the_lock_the_combination_and_middle_angle_are_honest(offset: float) -> None:
    """Two directions (an accelerometer and a magnetometer), pitch at or near +90 deg. The
    combination a1 + kappa a3 is a smooth function of the rotation everywhere; the middle angle only
    away from the lock (at it, pi/2 - a2 is the distance to the locked circle, the norm of a 2-D
    error, which the linear standard error does not describe), so a2 is checked at 10 sd."""
    rng = np.random.default_rng(6)
    n, sigma, seq = 20_000, 1e-4, "ZYX"
    truth = np.column_stack([rng.uniform(-3, 3, n), np.full(n, math.pi / 2 - offset), rng.uniform(-3, 3, n)])
    body, reference = _observations(eulerlab.compose(truth, seq), 2, sigma, rng)
    res = fit_vectors(body, reference, seq, sigma=sigma)
    _, zc = _z(res, truth, seq)
    z2 = (res.angles[:, 1] - truth[:, 1]) / res.stderr[:, 1]
    checked = [("a1 + kappa a3", zc)] + ([("a2", z2)] if offset > 3 * sigma else [])
    for name, z in checked:
        rms = float(np.sqrt(np.mean(z**2)))
        assert 0.96 <= rms <= 1.04, f"{name}: RMS of error / stderr = {rms:.3f}, expected ~1 [{offset} from lock]"
    if offset < sigma:  # at the lock: flagged unless the 2-D error's norm exceeds 3 sd (~1% of rows)
        assert res.locked.mean() > 0.98, f"{(~res.locked).sum()} rows at {offset} rad from the lock not flagged"
    else:  # 10 sd away: only rows whose geometry leaves the middle angle that uncertain
        assert res.locked.mean() < 0.1, f"{res.locked.mean():.3f} flagged locked at {offset} rad (sigma {sigma})"


def test_at_the_exact_lock_a1_and_a3_are_free_and_the_rest_is_not() -> None:
    truth = np.array([[0.3, math.pi / 2, -0.2], [1.0, -math.pi / 2, 0.5]])  # exactly locked, noise-free
    rot = eulerlab.compose(truth, "ZYX")
    body = np.array([[0.0, 0.0, 1.0], [0.6, 0.0, 0.8], [0.0, 1.0, 0.0]])
    res = fit_vectors(np.broadcast_to(body, (2, 3, 3)), np.einsum("nij,kj->nki", rot, body), "ZYX", sigma=0.01,
                      weights=[1.0, 0.5, 2.0])
    assert np.isinf(res.stderr[:, [0, 2]]).all() and np.isfinite(res.stderr[:, 1]).all(), res.stderr
    assert np.isfinite(res.combination_stderr).all() and res.locked.all(), (res.combination_stderr, res.locked)


def test_the_combination_error_is_for_the_reported_combination_at_zero_pitch() -> None:
    """At a2 = 0 exactly either sign describes the combination; its error must be the one of the
    kappa reported (continuous with a2 = 1e-9, on the same side), with anisotropic information."""
    body = np.array([[0.0, 0.0, 1.0], [0.6, 0.0, 0.8], [0.0, 1.0, 0.0]])
    out = {}
    for mid in (0.0, 1e-9, -1e-9):
        rot = eulerlab.compose([0.4, mid, -0.7], "ZYX")
        res = fit_vectors(body, body @ rot.T, "ZYX", sigma=0.01, weights=[1.0, 0.1, 3.0])
        out[mid] = (float(res.kappa), float(res.combination_stderr))
    kappa, err = out[0.0]
    (same,) = [v for m, v in out.items() if m != 0.0 and v[0] == kappa]  # the side with that sign
    assert math.isclose(err, same[1], rel_tol=1e-6), f"at a2 = 0: {out[0.0]}, next to it: {out}"


def test_parallel_directions_leave_one_axis_free() -> None:
    body = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, -3.0]])
    reference = np.array([[1.0, 0.0, 0.0], [-2.0, 0.0, 0.0]])
    res = fit_vectors(body, reference, "ZYX", sigma=0.01)
    assert res.status.startswith("underdetermined (parallel directions)") and "[0.0, 0.0, 1.0]" in res.status, \
        res.status
    assert np.allclose(res.rotation @ [0, 0, 1.0], [1.0, 0, 0], atol=1e-15), "the observed direction must be matched"
    assert np.isinf(res.stderr).any() and np.isfinite(res.angles).all(), (res.angles, res.stderr)
    assert np.isinf(np.diag(res.cov_tangent)).sum() >= 1, res.cov_tangent


def test_one_direction_without_sigma_cannot_estimate_it() -> None:
    res = fit_vectors([[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]], "ZYX")
    assert res.status.startswith("underdetermined (one direction)"), res.status
    assert math.isnan(float(res.sigma)) and np.isfinite(res.angles).all(), (res.sigma, res.angles)


def test_a_zero_weight_drops_a_direction() -> None:
    rng = np.random.default_rng(7)
    rot = Rotation.random(1, random_state=7).as_matrix()
    body, reference = _observations(rot, 3, 0.01, rng)
    dropped = fit_vectors(body, reference, "ZYX", weights=[1.0, 0.0, 1.0])
    only_two = fit_vectors(body[:, [0, 2]], reference[:, [0, 2]], "ZYX")
    assert np.allclose(dropped.rotation, only_two.rotation, atol=1e-15), "a zero weight must drop its direction"
    none = fit_vectors(body, reference, "ZYX", weights=[0.0, 0.0, 0.0])
    assert none.status[0] == "no direction with weight > 0" and np.isnan(none.angles).all(), none.status


def test_matrix_fit_and_vector_fit_agree_on_the_columns_of_a_rotation() -> None:
    """The basis vectors observed as the (unit) columns of M: the attitude profile matrix is M, so
    the vector fit is the matrix fit of M."""
    rng = np.random.default_rng(8)
    m = Rotation.random(50, random_state=8).as_matrix() + 1e-3 * rng.normal(size=(50, 3, 3))
    m /= np.linalg.norm(m, axis=1, keepdims=True)  # unit columns: fit_vectors takes directions
    basis = np.broadcast_to(np.eye(3), (50, 3, 3))
    by_vectors = fit_vectors(basis, np.swapaxes(m, 1, 2), "ZYX")  # reference_i = column i of M = M e_i
    by_matrix = fit(m, "ZYX")
    assert np.max(np.abs(by_vectors.rotation - by_matrix.rotation)) < 1e-14
    # the basis gives the information 2 I / sigma^2 of a measured matrix: the same uncertainties
    v, mm = fit_vectors(basis, np.swapaxes(m, 1, 2), "ZYX", sigma=0.01), fit(m, "ZYX", sigma=0.01)
    np.testing.assert_allclose(v.stderr, mm.stderr, rtol=1e-9, atol=0)
    np.testing.assert_allclose(v.combination_stderr, mm.combination_stderr, rtol=1e-9, atol=0)


def test_bad_rows_are_reported_and_the_batch_goes_on() -> None:
    rng = np.random.default_rng(9)
    body, reference = _observations(Rotation.random(4, random_state=9).as_matrix(), 2, 0.01, rng)
    before = body.copy()
    body[1, 0, 2] = np.nan
    body[2, 1] = 0.0
    res = fit_vectors(body, reference, "ZYX")
    assert list(res.status) == ["ok", "non-finite", "zero-length vector", "ok"], list(res.status)
    assert np.isnan(res.angles[1:3]).all() and np.isfinite(res.angles[[0, 3]]).all(), res.angles
    body[1, 0, 2], body[2, 1] = before[1, 0, 2], before[2, 1]
    assert np.array_equal(body, before), "fit_vectors changed its input"


BAD = {
    "mismatched-shapes": ({"body": np.ones((2, 3)), "reference": np.ones((3, 3))}, "same shape"),
    "not-3-vectors": ({"body": np.ones((2, 2)), "reference": np.ones((2, 2))}, r"body must have shape .*\(2, 2\)"),
    "no-directions": ({"body": np.ones((0, 3)), "reference": np.ones((0, 3))}, "at least one direction"),
    "negative-weight": ({"weights": [1.0, -1.0]}, r"weights\[1\] must be a finite number >= 0, got -1.0"),
    "weights-shape": ({"weights": [1.0, 1.0, 1.0]}, r"weights must have shape \(2,\) or \(1, 2\)"),
    "bad-sigma": ({"sigma": -0.1}, "sigma must be a positive finite number"),
    "unknown-loss": ({"loss": "tukey"}, r"loss must be one of \('l2', 'huber', 'cauchy'\), got 'tukey'"),
    "bad-scale": ({"loss": "huber", "scale": 0.0}, "scale must be a finite real number > 0, got 0.0"),
    "two-axis": ({"seq": "XZ"}, "three-axis sequence, got 'XZ'"),
    "complex": ({"body": np.ones((2, 3), dtype=complex)}, "body"),
}


@pytest.mark.parametrize(("override", "message"), BAD.values(), ids=BAD.keys())
def test_bad_input_is_refused_with_the_value(override: dict, message: str) -> None:
    kwargs = {"body": np.eye(3)[:2], "reference": np.eye(3)[[1, 0]], "seq": "ZYX", **override}
    with pytest.raises(ValueError, match=message):
        fit_vectors(kwargs.pop("body"), kwargs.pop("reference"), kwargs.pop("seq"), **kwargs)


def test_degrees_scale_the_angles_only() -> None:
    rng = np.random.default_rng(10)
    body, reference = _observations(Rotation.random(3, random_state=10).as_matrix(), 3, 0.01, rng)
    rad, deg = fit_vectors(body, reference, "ZYX", sigma=0.01), fit_vectors(body, reference, "ZYX", sigma=0.01,
                                                                             degrees=True)
    np.testing.assert_allclose(deg.angles, np.degrees(rad.angles), rtol=1e-15, atol=0)
    np.testing.assert_allclose(deg.stderr, np.degrees(rad.stderr), rtol=1e-15, atol=0)
    assert np.array_equal(deg.rotation, rad.rotation) and np.array_equal(deg.sigma, rad.sigma)


@pytest.mark.parametrize("loss", ["huber", "cauchy"])
def test_a_robust_loss_discounts_a_gross_outlier(loss: str) -> None:
    rng = np.random.default_rng(12)
    rot = Rotation.random(200, random_state=12).as_matrix()
    body, reference = _observations(rot, 8, 1e-3, rng)
    body[:, 3] = rng.normal(size=(200, 3))  # one direction of every row is garbage
    plain, robust = fit_vectors(body, reference, "ZYX"), fit_vectors(body, reference, "ZYX", loss=loss)
    err = {name: np.degrees(np.linalg.norm(eulerlab.so3.log(np.swapaxes(rot, 1, 2) @ r.rotation), axis=1)).max()
           for name, r in (("l2", plain), (loss, robust))}
    assert err[loss] < 0.2 and err["l2"] > 5, f"worst attitude error (deg): {err} (noise alone: ~0.06)"
    assert robust.loss_weights.shape == (200, 8) and np.all(robust.loss_weights[:, 3] < 0.05), robust.loss_weights[:3]
    assert np.all(plain.loss_weights == 1.0), "least squares weighs every direction 1"
    assert robust.converged.all() and set(robust.result) == {"successful"}, set(robust.result)


@pytest.mark.parametrize("length", [1e-300, 1e-150, 1e150, 1e300], ids=lambda v: f"{v:g}")
def test_directions_of_any_length_are_directions(length: float) -> None:
    """Vectors are normalised without overflow or underflow (the fuzz test found 1e200 overflowing
    the norm): any finite nonzero length gives the same fit, with no floating-point warning."""
    rng = np.random.default_rng(13)
    body, reference = _observations(Rotation.random(3, random_state=13).as_matrix(), 3, 0.01, rng)
    unit = fit_vectors(body, reference, "ZYX")
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        scaled = fit_vectors(body * length, reference / length, "ZYX")
    assert np.allclose(scaled.rotation, unit.rotation, rtol=0, atol=1e-15), f"length {length:g} changed the fit"


@pytest.mark.parametrize("loss", ["huber", "cauchy"])
def test_a_robust_batch_with_bad_rows_warns_nothing(loss: str) -> None:
    """Rows that are not fitted are NaN with a status; the robust scale of their empty rows must not
    leak numpy's "All-NaN slice" RuntimeWarning to the user."""
    rng = np.random.default_rng(9)
    body, reference = _observations(Rotation.random(4, random_state=9).as_matrix(), 3, 0.01, rng)
    body[1, 0, 0] = np.nan
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        res = fit_vectors(body, reference, "ZYX", loss=loss)
    assert list(res.status) == ["ok", "non-finite", "ok", "ok"], list(res.status)
