"""The closed-form three-axis fit (SVD projection, numpy) against the iterative optimistix path, and
the shared covariance mapping (also at the exact lock). The persistent jax compilation cache is
checked in tests/test_fit_exported.py, in the fresh processes that check the exported programs."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from collections.abc import Callable

import numpy as np
import pytest

import eulerlab
from eulerlab import ambiguity, so3
from eulerlab.conventions import Convention
from eulerlab.fitting import FitResult, fit
from eulerlab.fitting._closed_form import angle_covariance, combination_stderr, lock_cosine, polar_rotation
from eulerlab.fitting._jacobian import body_jacobian

SEQS = ["ZYX", "xyz", "XZY", "ZXZ", "yzy", "zxz"]
SIGMA = 0.01
TOL = 1e-12


def _lock(conv: Convention) -> float:
    return math.pi / 2 if conv.is_tait_bryan else 0.0


def _near_lock(conv: Convention, d: float, n: int, seed: int) -> np.ndarray:
    """n exact rotations at distance d (radians) from the lock (the canonical side of it)."""
    rng = np.random.default_rng(seed)
    mid = _lock(conv) + (-d if conv.is_tait_bryan else d)
    a = np.stack([rng.uniform(-3, 3, n), np.full(n, mid), rng.uniform(-3, 3, n)], axis=1)
    out: np.ndarray = eulerlab.compose(a, conv)
    return out


def _random(conv: Convention) -> np.ndarray:
    rng = np.random.default_rng(11)
    return so3.random_rotations(40, rng) + SIGMA * rng.standard_normal((40, 3, 3))


def _noisy(conv: Convention) -> np.ndarray:
    rng = np.random.default_rng(12)
    return so3.random_rotations(40, rng) + 0.08 * rng.standard_normal((40, 3, 3))


def _near(conv: Convention) -> np.ndarray:
    # 1e-3 rad: within 3 sd of the lock at SIGMA (flagged locked), still conditioned well enough
    # (angle sensitivity ~ eps / d) for a 1e-12 comparison of the angles themselves
    return _near_lock(conv, 1e-3, 20, 13)


def _bad_rows(conv: Convention) -> np.ndarray:
    m = _random(conv)[:8].copy()
    m[1, 0, 0] = np.nan
    m[3] = -m[3]
    m[4] = 3 * m[4] + 1
    m[6] = 1e200 * so3.random_rotations(1, seed=3)[0]
    return m


CASES: dict[str, Callable[[Convention], np.ndarray]] = {
    "random": _random, "noisy": _noisy, "near-lock": _near, "bad-rows": _bad_rows}


def _both(m: np.ndarray, seq: str, **kw: object) -> tuple[FitResult, FitResult]:
    return fit(m, seq, method="closed-form", **kw), fit(m, seq, method="iterative", **kw)  # type: ignore[arg-type]


def _close(name: str, a: np.ndarray, b: np.ndarray, seq: str, case: str, rtol: float = TOL) -> None:
    """Equal where both are finite (to rtol relative to the row's largest finite magnitude, and
    absolute below 1), with the same NaN and inf pattern."""
    same_pattern = np.array_equal(np.isnan(a), np.isnan(b)) and np.array_equal(
        np.where(np.isinf(a), a, 0), np.where(np.isinf(b), b, 0))
    assert same_pattern, f"{name}: NaN/inf differ: closed form {a}, but iterative gives {b} [{seq}, {case}]"
    fin = np.isfinite(a)
    err = np.abs(np.where(fin, a, 0) - np.where(fin, b, 0))
    scale = np.maximum(1.0, np.abs(np.where(fin, b, 0)).reshape(len(b), -1).max(axis=1))
    worst = float(np.max(err.reshape(len(b), -1).max(axis=1) / scale)) if err.size else 0.0
    assert worst <= rtol, f"{name}: closed form and iterative differ by {worst:.3g} (relative), " \
                          f"should be <= {rtol:g} [{seq}, {case}]"


@pytest.mark.parametrize("case", list(CASES))
@pytest.mark.parametrize("seq", SEQS)
def test_closed_form_agrees_with_the_iterative_path(seq: str, case: str) -> None:
    conv = eulerlab.convention(seq)
    m = CASES[case](conv)
    cf, it = _both(m, seq, sigma=None if case == "noisy" else SIGMA)
    for name in ("angles", "cov", "stderr", "residual", "sigma", "rotation", "lock_distance", "combination_stderr"):
        _close(name, getattr(cf, name), getattr(it, name), seq, case)
    _close("combination", ambiguity.wrap(cf.combination - it.combination), np.zeros(len(m)) * it.combination,
           seq, case)
    for name in ("status", "locked", "converged", "result", "kappa"):
        a, b = getattr(cf, name), getattr(it, name)
        assert np.array_equal(a, b, equal_nan=a.dtype.kind == "f"), \
            f"{name}: closed form {a}, but iterative gives {b} [{seq}, {case}]"
    if case == "bad-rows":
        assert [s[:9] for s in cf.status] == ["ok", "non-finit", "ok", "reflectio", "far from ", "ok", "far from ",
                                              "ok"], f"statuses {list(cf.status)} [{seq}]"
        good = cf.status == "ok"
        assert np.isfinite(cf.angles[good]).all() and np.isnan(cf.angles[~good]).all(), \
            f"good rows fitted, bad rows NaN, got {cf.angles} [{seq}]"
        assert list(cf.result) == ["successful" if g else "" for g in good], f"result {list(cf.result)} [{seq}]"


@pytest.mark.parametrize("d", [0.0, 1e-9, 1e-6], ids=["exact-lock", "1e-9-from-lock", "1e-6-from-lock"])
@pytest.mark.parametrize("seq", SEQS)
def test_at_and_next_to_the_lock_both_paths_fit_the_same_rotation(seq: str, d: float) -> None:
    """At the lock a1 and a3 are not defined separately, next to it they are as ill-conditioned as
    eps / d: compare what is well defined (the rotation, a2, the combination, the uncertainties)."""
    conv = eulerlab.convention(seq)
    m = _near_lock(conv, d, 12, 14)
    cf, it = _both(m, seq, sigma=SIGMA)
    for name in ("rotation", "residual", "lock_distance", "combination_stderr"):
        _close(name, getattr(cf, name), getattr(it, name), seq, f"d={d}")
    _close("a2", cf.angles[:, 1:2], it.angles[:, 1:2], seq, f"d={d}")
    _close("combination", ambiguity.wrap(cf.combination - it.combination)[:, None], np.zeros((len(m), 1)),
           seq, f"d={d}")
    # the covariance depends on a2 through 1 / (1 - c^2) ~ 1 / d^2: relative sensitivity 2 eps / d
    _close("stderr", cf.stderr, it.stderr, seq, f"d={d}", rtol=TOL if d == 0 else max(TOL, 8e-16 / d))
    assert cf.locked.all() and it.locked.all(), f"locked: {cf.locked}, {it.locked} [{seq}, d={d}]"


@pytest.mark.parametrize("method", ["closed-form", "iterative"])
@pytest.mark.parametrize("seq", SEQS)
def test_at_the_exact_lock_only_the_outer_angles_are_unidentified(seq: str, method: str) -> None:
    """The lock frees a1 - kappa a3, not a2: sd(a2) = sigma / sqrt(2) (it was inf), sd(a1) = sd(a3) = inf,
    cov(a1, a3) = -kappa inf, and the combination keeps sigma / sqrt(2)."""
    conv = eulerlab.convention(seq)
    res = fit(eulerlab.compose([0.3, _lock(conv), 0.0], conv), seq, sigma=SIGMA, method=method)
    want = SIGMA / math.sqrt(2)
    assert res.stderr[1] == pytest.approx(want, rel=1e-14), f"sd(a2) = {res.stderr[1]}, should be {want} [{seq}]"
    assert np.isinf(res.stderr[[0, 2]]).all(), f"sd(a1), sd(a3) = {res.stderr[[0, 2]]}, should be inf [{seq}]"
    kappa = res.kappa
    assert res.cov[0, 2] == -kappa * math.inf and res.cov[2, 0] == res.cov[0, 2], \
        f"cov(a1, a3) = {res.cov[0, 2]}, should be {-kappa * math.inf} [{seq}]"
    assert res.cov[0, 1] == res.cov[1, 2] == 0.0, f"cov with a2 {res.cov[0, 1]}, {res.cov[1, 2]}, should be 0 [{seq}]"
    assert res.combination_stderr == pytest.approx(want, rel=1e-14), \
        f"combination sd {res.combination_stderr}, should be {want} [{seq}]"


def _fd_body_jacobian(angles: np.ndarray, conv: Convention, h: float = 1e-6) -> np.ndarray:
    """(n, 3, k): vee(R^T dR/da_j) by central differences of eulerlab.compose (an independent
    reference for the body Jacobian)."""
    r = eulerlab.compose(angles, conv)
    cols = []
    for j in range(conv.n_axes):
        e = np.zeros(conv.n_axes)
        e[j] = h
        d = np.swapaxes(r, 1, 2) @ (eulerlab.compose(angles + e, conv) - eulerlab.compose(angles - e, conv)) / (2 * h)
        cols.append(np.stack([d[:, 2, 1] - d[:, 1, 2], d[:, 0, 2] - d[:, 2, 0], d[:, 1, 0] - d[:, 0, 1]], axis=1) / 2)
    return np.stack(cols, axis=2)


@pytest.mark.parametrize("seq", [*SEQS, "XZ", "zy", "YX", "Z", "x"])
def test_the_body_jacobian_is_the_derivative_of_compose(seq: str) -> None:
    """The one body Jacobian (numpy, exact, any number of axes) equals the finite differences of compose."""
    conv = eulerlab.convention(seq)
    angles = np.random.default_rng(14).uniform(-3, 3, (25, conv.n_axes))
    _close("body Jacobian", body_jacobian(angles, conv), _fd_body_jacobian(angles, conv), seq, "central differences",
           rtol=1e-8)


@pytest.mark.parametrize("noise", [0.0, 1e-3, 0.05, 0.12], ids=["exact", "1e-3", "0.05", "0.12"])
def test_the_polar_rotation_is_the_svd_projection(noise: float) -> None:
    """Newton's polar iteration (the closed form's projection) gives the SVD projection's rotation
    to rounding, orthogonal to rounding, and each row's bits do not depend on its batch."""
    rng = np.random.default_rng(16)
    m = so3.random_rotations(400, rng) + noise * rng.standard_normal((400, 3, 3))
    m = m[fit(m, "ZYX").status == "ok"]  # the rows the fit projects: det > 0, near a rotation
    got, want = polar_rotation(m), so3.project(m)
    err = float(np.abs(got - want).max())
    assert err <= 1e-14, f"polar factor and SVD projection differ by {err:.3g}, should be <= 1e-14 [noise {noise}]"
    orth = float(np.abs(got @ got.transpose(0, 2, 1) - np.eye(3)).max())
    assert orth <= 1e-15, f"max |R R^T - I| = {orth:.3g}, should be <= 1e-15 [noise {noise}]"
    before = m.copy()
    alone = np.concatenate([polar_rotation(m[i:i + 1]) for i in range(0, len(m), 37)])
    assert np.array_equal(alone, got[::37]), f"a row alone and in its batch differ [noise {noise}]"
    assert np.array_equal(m, before), f"the input matrices were changed [noise {noise}]"


@pytest.mark.parametrize("seq", SEQS)
def test_closed_form_covariance_is_the_body_jacobian_mapping(seq: str) -> None:
    """sigma^2 / 2 (B^T B)^-1 with B the body Jacobian of compose (checked against finite differences
    above) equals the closed form, and the combination's sd equals sqrt(g^T cov_w g) with g its
    finite-difference gradient in w."""
    conv = eulerlab.convention(seq)
    rng = np.random.default_rng(15)
    rot = so3.random_rotations(30, rng)
    angles = eulerlab.decompose(rot, seq)
    sig = rng.uniform(0.001, 0.1, 30)
    b = body_jacobian(angles, conv)
    want = (sig**2 / 2)[:, None, None] * np.linalg.inv(np.einsum("nik,nil->nkl", b, b))
    cov, stderr = angle_covariance(angles, conv, sig)
    _close("cov", cov / want.max(axis=(1, 2))[:, None, None], want / want.max(axis=(1, 2))[:, None, None],
           seq, "B^T B", rtol=1e-12)
    c, q = lock_cosine(angles[:, 1], conv)
    _close("1 - c^2", (1 - c**2)[:, None], q[:, None], seq, "B^T B", rtol=1e-14)
    kappa = ambiguity.identifiable_sign(angles[:, 1], conv)
    h, grads = 1e-6, []
    for j in range(3):
        e = np.zeros(3)
        e[j] = h
        plus, minus = eulerlab.decompose(rot @ so3.exp(e), seq), eulerlab.decompose(rot @ so3.exp(-e), seq)
        grads.append(ambiguity.wrap(plus[:, 0] + kappa * plus[:, 2] - minus[:, 0] - kappa * minus[:, 2]) / (2 * h))
    g = np.stack(grads, axis=1)
    fd = sig / math.sqrt(2) * np.linalg.norm(g, axis=1)
    _close("combination sd", combination_stderr(angles, conv, sig)[:, None], fd[:, None], seq, "FD", rtol=1e-6)


def test_tangent_covariance_is_the_fisher_information_not_the_observed_hessian() -> None:
    """On R = R_hat exp(hat(w)) the Gauss–Newton matrix J^T J is exactly 2 I (the expected, Fisher,
    information 2 / sigma^2 I: what cov_tangent reports), while the exact Hessian of |M - R|^2 is
    2 (tr(A) I - A), A = R_hat^T M, with eigenvalues 2 (s_j + s_k) from the singular values."""
    rng = np.random.default_rng(16)
    m = so3.random_rotations(1, rng)[0] + 0.05 * rng.standard_normal((3, 3))
    res = fit(m, "ZYX", sigma=0.05)
    r = res.rotation
    s = np.linalg.svd(m, compute_uv=False) * np.array([1, 1, np.sign(np.linalg.det(m))])

    def resid(w: np.ndarray) -> np.ndarray:
        out: np.ndarray = (r @ so3.exp(w) - m).ravel()
        return out

    h = 1e-5
    jac = np.stack([(resid(h * e) - resid(-h * e)) / (2 * h) for e in np.eye(3)], axis=1)
    np.testing.assert_allclose(jac.T @ jac, 2 * np.eye(3), atol=1e-8, err_msg="J^T J should be 2 I")
    hess = np.array([[(np.sum(resid(h * (ei + ej)) ** 2) - np.sum(resid(h * (ei - ej)) ** 2)
                       - np.sum(resid(h * (ej - ei)) ** 2) + np.sum(resid(-h * (ei + ej)) ** 2)) / (4 * h * h)
                      for ej in np.eye(3)] for ei in np.eye(3)])
    pairs = np.sort([2 * (s[0] + s[1]), 2 * (s[0] + s[2]), 2 * (s[1] + s[2])])
    np.testing.assert_allclose(np.sort(np.linalg.eigvalsh(hess)), pairs, rtol=1e-5,
                               err_msg="the exact Hessian's eigenvalues should be 2 (s_j + s_k)")
    np.testing.assert_allclose(res.cov_tangent, 0.05**2 / 2 * np.eye(3), rtol=1e-15,
                               err_msg="cov_tangent should be the Fisher one, sigma^2 / 2 I")


@pytest.mark.parametrize(("kwargs", "words"), [
    ({"method": "newton"}, ("method", "newton")),
    ({"method": "closed-form", "bounds": [(-1, 1)] * 3}, ("closed-form", "bounds")),
    ({"method": 3}, ("method", "3")),
], ids=["unknown-method", "closed-form-with-bounds", "method-not-text"])
def test_bad_method_is_refused(kwargs: dict[str, object], words: tuple[str, ...]) -> None:
    with pytest.raises(ValueError) as info:
        fit(np.eye(3), "ZYX", **kwargs)  # type: ignore[arg-type]
    assert all(w in str(info.value) for w in words), f"message {info.value} should name {words}"


def test_closed_form_for_a_two_axis_sequence_is_refused() -> None:
    with pytest.raises(ValueError, match="'XZ' has 2 axes"):
        fit(np.eye(3), "XZ", method="closed-form")


def _run(code: str, env: dict[str, str]) -> dict[str, object]:
    """Run ``code`` in a fresh interpreter (it prints one JSON line); return what it printed."""
    full = {k: v for k, v in os.environ.items() if not k.startswith("JAX_") and k != "EULERLAB_NO_JAX_CACHE"}
    out = subprocess.run([sys.executable, "-c", code], env={**full, **env}, capture_output=True, text=True,
                         timeout=120)
    assert out.returncode == 0, f"the subprocess failed: {out.stderr[-2000:]}"
    result: dict[str, object] = json.loads(out.stdout.strip().splitlines()[-1])
    return result


def test_the_default_fit_imports_no_jax() -> None:
    got = _run("import sys, json, numpy as np; from eulerlab.fitting import fit; "
               "r = fit(np.eye(3) + 0.01, 'ZYX'); print(json.dumps({'jax': 'jax' in sys.modules, "
               "'optimistix': 'optimistix' in sys.modules, 'result': r.result}))", {})
    assert got == {"jax": False, "optimistix": False, "result": "successful"}, \
        f"the closed-form fit should not import jax or optimistix, got {got}"
