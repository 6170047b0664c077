"""Exact i.i.d. draws from the matrix-Fisher distribution on SO(3), p(R) ~ exp(tr(F^T R)).

Through unit quaternions q (R = R(q), a double cover that maps the uniform measure on S^3 to the
Haar measure), tr(F^T R(q)) = q^T K q with K a symmetric 4 x 4 matrix linear in F, so q follows a
Bingham distribution on S^3. That is sampled exactly by rejection from an angular central Gaussian
envelope (Kent, Ganeiber & Mardia 2013, "A new method to simulate the Bingham and related
distributions in directional data analysis with applications", arXiv:1310.8110): with A = l_max I - K
(positive semi-definite, smallest eigenvalue 0) and b solving sum_i 1 / (b + 2 lambda_i(A)) = 1,
draw y ~ N(0, Omega^-1), Omega = I + 2 A / b, x = y / |y|, and accept with probability
exp(-x^T A x) (x^T Omega x)^2 exp((4 - b) / 2) (b / 4)^2 (<= 1). The acceptance rate stays above
~50% however concentrated the distribution is, so there is no tuning and no burn-in.

This is the posterior of a measured matrix M with i.i.d. Gaussian entry noise sigma and the Haar
prior (F = M / sigma^2), used by ``posterior(method="exact")`` and as the reference the emcee
sampler is validated against.
"""

from __future__ import annotations

import math

import numpy as np

from .. import _rotations

__all__ = ["bingham_matrix", "sample_matrix_fisher"]


def _quadratic_forms() -> np.ndarray:
    """(3, 3, 4, 4): R_ij(q) = q^T Q[i, j] q for q = (w, x, y, z) (the unit-quaternion rotation)."""
    q = np.zeros((3, 3, 4, 4))

    def put(i: int, j: int, terms: list[tuple[float, int, int]]) -> None:
        for coef, a, b in terms:  # coef * q_a q_b, split symmetrically
            q[i, j, a, b] += coef / 2
            q[i, j, b, a] += coef / 2

    w, x, y, z = range(4)
    put(0, 0, [(1, w, w), (1, x, x), (-1, y, y), (-1, z, z)])
    put(1, 1, [(1, w, w), (-1, x, x), (1, y, y), (-1, z, z)])
    put(2, 2, [(1, w, w), (-1, x, x), (-1, y, y), (1, z, z)])
    put(0, 1, [(2, x, y), (-2, w, z)])
    put(1, 0, [(2, x, y), (2, w, z)])
    put(0, 2, [(2, x, z), (2, w, y)])
    put(2, 0, [(2, x, z), (-2, w, y)])
    put(1, 2, [(2, y, z), (-2, w, x)])
    put(2, 1, [(2, y, z), (2, w, x)])
    return q


_Q = _quadratic_forms()


def bingham_matrix(f: np.ndarray) -> np.ndarray:
    """(4, 4) K with tr(F^T R(q)) = q^T K q for unit quaternions q = (w, x, y, z)."""
    k: np.ndarray = np.einsum("ij,ijab->ab", np.asarray(f, dtype=float), _Q)
    return k


def sample_matrix_fisher(f: np.ndarray, n: int, rng: np.random.Generator) -> tuple[np.ndarray, float]:
    """``n`` i.i.d. rotations (n, 3, 3) from p(R) ~ exp(tr(F^T R)), and the acceptance rate."""
    from scipy.optimize import brentq  # here, not at the top: scipy.optimize costs ~40 MB and 0.1 s to import

    k = bingham_matrix(f)
    lam, vecs = np.linalg.eigh(k)
    a_eig = lam[-1] - lam  # eigenvalues of A = l_max I - K, >= 0, the last 0
    # sum 1 / (b + 2 a_i) = 1 has one root in (0, 4]: the sum falls from inf at b = 0+ (a_4 = 0) to <= 1 at 4
    b = 4.0 if np.all(a_eig == 0) else brentq(lambda t: float(np.sum(1 / (t + 2 * a_eig)) - 1), 1e-12, 4.0,
                                               xtol=1e-14)
    omega = 1 + 2 * a_eig / b  # Omega = V diag(omega) V^T
    log_m = -(4 - b) / 2 + 2 * math.log(4 / b)  # the envelope's bound, log M*
    out: list[np.ndarray] = []
    tried = accepted = 0
    while accepted < n:
        m = max(64, int(1.3 * (n - accepted) / max(accepted / tried, 0.3) if tried else 2 * n))
        y = rng.standard_normal((m, 4)) / np.sqrt(omega)  # N(0, Omega^-1) in the eigenbasis
        x = y / np.linalg.norm(y, axis=1, keepdims=True)
        log_accept = -(x * x) @ a_eig + 2 * np.log((x * x) @ omega) - log_m
        keep = np.log(rng.uniform(size=m)) < log_accept
        out.append(x[keep] @ vecs.T)  # back to (w, x, y, z)
        tried += m
        accepted += int(keep.sum())
    quats = np.concatenate(out)[:n]
    rot = _rotations.quaternion_to_matrix(quats, scalar_first=True)
    return rot, accepted / tried
