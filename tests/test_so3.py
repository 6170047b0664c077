"""SO(3) tools: hat/vee, exp/log, projection, geodesic distance, Haar sampling and density."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import integrate, stats
from scipy.spatial.transform import Rotation

import eulerlab
from eulerlab import so3
from eulerlab.conventions import PROPER_EULER, TAIT_BRYAN


def _rotvecs(angles: np.ndarray, seed: int = 0) -> np.ndarray:
    axes = np.random.default_rng(seed).standard_normal((angles.size, 3))
    return axes / np.linalg.norm(axes, axis=1, keepdims=True) * angles[:, None]


def test_hat_vee() -> None:
    w = np.random.default_rng(0).standard_normal((10, 3))
    v = np.random.default_rng(1).standard_normal((10, 3))
    np.testing.assert_allclose(so3.hat(w) @ v[..., None], np.cross(w, v)[..., None], atol=1e-15)
    np.testing.assert_array_equal(so3.vee(so3.hat(w)), w)


@pytest.mark.parametrize("angle", [0.0, 1e-300, 1e-12, 1e-8, 1e-4, 0.5, 2.0, np.pi - 1e-6, np.pi - 1e-12],
                         ids=lambda a: f"{a:.3g}")
def test_exp_log_round_trip_against_scipy(angle: float) -> None:
    w = _rotvecs(np.full(50, angle))
    r = so3.exp(w)
    np.testing.assert_allclose(r, Rotation.from_rotvec(w).as_matrix(), atol=2e-15)
    back = so3.log(r)
    # near pi the rotation vector is only defined up to sign: compare matrices there
    err = np.max(np.abs(so3.exp(back) - r))
    assert err < 2e-15, f"exp(log(R)) is {err:.3g} from R at angle {angle}"
    if angle < 3:
        np.testing.assert_allclose(back, w, rtol=1e-12, atol=1e-300)


def test_log_norm_is_the_geodesic_angle() -> None:
    r = so3.random_rotations(1000, seed=2)
    np.testing.assert_allclose(np.linalg.norm(so3.log(r), axis=1),
                               np.linalg.norm(Rotation.from_matrix(r).as_rotvec(), axis=1), atol=1e-12)
    np.testing.assert_allclose(so3.geodesic_distance(np.eye(3), r), np.linalg.norm(so3.log(r), axis=1),
                               atol=1e-14)


def test_geodesic_distance_near_zero_and_pi() -> None:
    for angle in (1e-10, np.pi - 1e-10):
        r = so3.exp(_rotvecs(np.array([angle])))[0]
        got = so3.geodesic_distance(np.eye(3), r)
        assert abs(got - angle) < 4e-16, f"geodesic distance {got!r}, expected {angle!r}"


def test_project_gives_the_nearest_rotation() -> None:
    rng = np.random.default_rng(3)
    r = so3.random_rotations(200, seed=rng)
    noisy = r + 0.01 * rng.standard_normal(r.shape)
    p = so3.project(noisy)
    np.testing.assert_allclose(p @ np.swapaxes(p, -1, -2), np.broadcast_to(np.eye(3), p.shape), atol=1e-14)
    assert np.all(np.linalg.det(p) > 0)
    # nearest: no nearby rotation is closer in Frobenius norm
    for k in range(5):
        base = np.linalg.norm(noisy[k] - p[k])
        for w in 1e-3 * rng.standard_normal((20, 3)):
            assert np.linalg.norm(noisy[k] - p[k] @ so3.exp(w)) >= base


def test_project_of_reflection_and_nan() -> None:
    p = so3.project(np.stack([-np.eye(3), np.full((3, 3), np.nan)]))
    np.testing.assert_allclose(np.linalg.det(p[0]), 1.0)
    assert np.isnan(p[1]).all()


def test_haar_samples_are_uniform() -> None:
    r = so3.random_rotations(200_000, seed=4)
    assert np.max(np.abs(r.mean(axis=0))) < 5e-3, "Haar mean of R should be 0"
    # the rotation angle t has density (1 - cos t) / pi on [0, pi]
    t = so3.geodesic_distance(np.eye(3), r)
    ks = stats.kstest(t, lambda x: (x - np.sin(x)) / np.pi)
    assert ks.pvalue > 1e-3, f"rotation angles are not Haar distributed (KS p = {ks.pvalue:.2g})"


@pytest.mark.parametrize("seq", TAIT_BRYAN + PROPER_EULER)
def test_haar_density_matches_samples_and_integrates_to_one(seq: str) -> None:
    conv = eulerlab.convention(seq)
    lo, hi = conv.ranges[1]
    total = integrate.quad(lambda m: so3.haar_density([0.0, m, 0.0], seq), lo, hi)[0] * (2 * np.pi) ** 2
    assert abs(total - 1) < 1e-12, f"Haar density integrates to {total}, expected 1"
    # the marginal of the middle angle: cdf (1 + sin m) / 2 (Tait–Bryan), (1 - cos m) / 2 (proper),
    # whose derivative is the density times (2 pi)^2
    cdf = (lambda m: (1 + np.sin(m)) / 2) if conv.is_tait_bryan else (lambda m: (1 - np.cos(m)) / 2)
    grid = np.linspace(lo + 1e-3, hi - 1e-3, 50)
    numeric = (cdf(grid + 1e-6) - cdf(grid - 1e-6)) / 2e-6
    dens = so3.haar_density(np.stack([0 * grid, grid, 0 * grid], -1), seq) * (2 * np.pi) ** 2
    np.testing.assert_allclose(dens, numeric, rtol=1e-6)
    mid = eulerlab.decompose(so3.random_rotations(100_000, seed=5), seq)[:, 1]
    ks = stats.kstest(mid, cdf)
    assert ks.pvalue > 1e-3, f"middle angles of Haar rotations do not follow the density (p={ks.pvalue:.2g})"


def test_haar_density_needs_three_axes() -> None:
    with pytest.raises(ValueError, match="three-axis"):
        so3.haar_density([0.1, 0.2], "XZ")
