"""The three-axis least-squares fit in closed form (numpy, batched, no jax), and the covariance
mapping that both of :func:`~eulerlab.fitting.fit`'s paths share.

Solution: for i.i.d. entry noise the minimiser of |M - R|_F^2 over SO(3) is the proper SVD
projection R_hat = U diag(1, 1, det(U V^T)) V^T of M = U S V^T (:func:`eulerlab.so3.project`).

Curvature: on R = R_hat exp(hat(w)) the cost is const - 2 tr(A exp(hat(w))) with A = R_hat^T M =
V S' V^T symmetric (S' = S with the last singular value's sign flipped when det(U V^T) < 0), so

* the exact Hessian of the cost is 2 (tr(A) I - A): eigenvalues 2 (s_j + s_k) along the body-frame
  directions V e_l (l the third index), the *observed* information (s_j + s_k) / sigma^2;
* the Gauss–Newton matrix J^T J of the residual M - R_hat exp(hat(w)) is exactly 2 I, the
  *expected* (Fisher) information 2 / sigma^2 I, whose inverse is the Cramér–Rao bound.

The two differ by O(sigma) relative (s_j = 1 + O(sigma)). ``FitResult.cov_tangent`` is documented
as, and stays, the Fisher one, sigma^2 / 2 I, in both paths.

Angles: the body-frame Jacobian B of compose has unit columns b1, b2, b3 with b2 orthogonal to b1
and b3 for every Euler sequence, and b1 . b3 = c = cos(a2) (proper Euler) or parity * sin(a2)
(Tait–Bryan), so B^T B = [[1, 0, c], [0, 1, 0], [c, 0, 1]] and cov_a = sigma^2 / 2 (B^T B)^-1 has
var(a2) = sigma^2 / 2 everywhere, also at the lock, where only a1 and a3 (not their combination)
become unidentifiable. The identifiable combination a1 + kappa a3 (kappa = sign(c)) has variance
sigma^2 / (1 + |c|).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import _rotations, ambiguity, so3
from ..conventions import Convention
from ._results import FitResult, result_names

__all__ = ["FREE_AXIS", "LOCK_DET", "POLAR_STEP", "POLAR_STEPS", "angle_covariance", "combination",
           "combination_stderr", "entry_sigma", "fit_closed_form", "information_covariances", "information_eigen",
           "least_squares_result", "lock_cosine", "polar_rotation", "proper_projection"]

#: det(B^T B) = 1 - c^2 at or below this counts as the exact lock (|a2 - lock| <~ 1e-12 rad):
#: there the outer angles' variances are inf (signed in their covariance), the rest stays finite
LOCK_DET = 1e-24
#: a direction of the Fisher information whose eigenvalue is below this fraction of the largest is
#: free (parallel vectors give exactly rank 2; rounding leaves ~1e-16 of the largest)
FREE_AXIS = 1e-10


def proper_projection(m: np.ndarray) -> np.ndarray:
    """(n, 3, 3): the least-squares rotation of each (n, 3, 3) measured matrix (the proper SVD
    projection, scale-invariant, NaN for rows that are not finite)."""
    out: np.ndarray = so3.project(m)
    return out


#: :func:`polar_rotation` stops a row once no entry moves by more than this in one Newton step
POLAR_STEP = 4e-16
#: ... or after this many steps (the measured rows it is given converge in at most 6)
POLAR_STEPS = 30


def polar_rotation(m: NDArray[np.float64]) -> NDArray[np.float64]:
    """(n, 3, 3): the orthogonal polar factor of each (n, 3, 3) matrix with det > 0, by Newton's
    iteration X <- (X + X^-T) / 2 (X^-T = cof(X) / det(X), entry by entry over the batch).

    For det(M) > 0 the polar factor U V^T of M = U S V^T is the proper projection
    :func:`proper_projection` computes by SVD: the same rotation, 10-15 times faster here, and
    orthogonal to 5e-16 (the SVD's: 3e-15). From a measured rotation (max |M M^T - I| <= 0.25,
    singular values in [0.86, 1.12]) it converges quadratically, in 4 steps at 1e-3 noise and 6 at
    the far end. Each row stops on its own (once its step is at most ``POLAR_STEP``), so its bits
    do not depend on the batch it came in (a dask chunk and the whole array agree).
    Only for matrices with det > 0 (the rows :func:`~._measured.row_status` calls "ok").
    """
    n = len(m)
    x = np.array(m.reshape(n, 9).T, dtype=np.float64, order="C")  # (9, n): the entries, row-major (a copy)
    rows = np.arange(n)
    for _ in range(POLAR_STEPS):
        if not rows.size:
            break
        part = x[:, rows] if rows.size < n else x
        a, b, c, d, e, f, g, h, i = part
        cof = np.stack([e * i - f * h, f * g - d * i, d * h - e * g,
                        c * h - b * i, a * i - c * g, b * g - a * h,
                        b * f - c * e, c * d - a * f, a * e - b * d])
        det = a * cof[0] + b * cof[1] + c * cof[2]
        step = 0.5 * (cof / det - part)  # X_new - X
        x[:, rows] = part + step
        rows = rows[np.max(np.abs(step), axis=0) > POLAR_STEP]
    out: NDArray[np.float64] = x.T.reshape(n, 3, 3)
    return out


def lock_cosine(middle: np.ndarray, conv: Convention) -> tuple[np.ndarray, np.ndarray]:
    """(c, 1 - c^2) for middle angles (radians, any shape): c = b1 . b3, the cosine between the
    first and third rotation axes seen in one frame (+-1 at the lock). 1 - c^2 is computed as
    sin^2 or cos^2 directly, so it keeps full relative accuracy next to the lock."""
    if conv.is_tait_bryan:
        return conv.parity * np.sin(middle), np.cos(middle) ** 2
    return np.cos(middle), np.sin(middle) ** 2


def angle_covariance(angles: np.ndarray, conv: Convention, sigma: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(cov (n, 3, 3), stderr (n, 3)) of three-axis angles (n, 3) radians given the tangent covariance
    sigma^2 / 2 I (sigma (n,)): sigma^2 / 2 (B^T B)^-1 in closed form. At the exact lock (1 - c^2 <=
    ``LOCK_DET``) the a1/a3 block is +-inf (the direction that moves a1 and a3 against each other
    is free) while var(a2) = sigma^2 / 2 and the cross terms with a2 (0) stay finite."""
    c, q = lock_cosine(angles[:, 1], conv)
    q = np.where(q > LOCK_DET, q, 0.0)
    half = sigma**2 / 2
    n = len(angles)
    with np.errstate(divide="ignore", invalid="ignore"):
        outer = np.where(q > 0, half / np.where(q > 0, q, 1.0), np.inf)
        cross = np.where(q > 0, -c * outer, -np.sign(c) * np.inf)
    cov = np.zeros((n, 3, 3))
    cov[:, 0, 0] = cov[:, 2, 2] = outer
    cov[:, 0, 2] = cov[:, 2, 0] = cross
    cov[:, 1, 1] = half
    bad = ~np.isfinite(c) | ~np.isfinite(half)
    cov[bad] = np.nan
    stderr = np.sqrt(np.diagonal(cov, axis1=1, axis2=2))
    return cov, stderr


def combination_stderr(angles: np.ndarray, conv: Convention, sigma: np.ndarray) -> np.ndarray:
    """(n,) standard error of a1 + kappa a3 (kappa = sign(c), as
    :func:`eulerlab.ambiguity.identifiable_sign`): sigma / sqrt(1 + |c|), from sigma / sqrt(2) at
    the lock to sigma at |c| = 0. Its gradient in w is (b1 + kappa b3) / (1 + |c|)."""
    c, _ = lock_cosine(angles[:, 1], conv)
    out: np.ndarray = sigma / np.sqrt(1 + np.abs(c))
    return out


def information_eigen(info: np.ndarray, good: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(eigenvalues (n, 3) ascending, eigenvectors (n, 3, 3) as columns, free (n, 3)) of the
    tangent-space information matrices (n, 3, 3) (identity for the rows not ``good``); a direction
    is free when its eigenvalue is at most ``FREE_AXIS`` of the largest."""
    lam, axes = np.linalg.eigh(np.where(good[:, None, None], info, np.eye(3)))
    return lam, axes, lam <= FREE_AXIS * lam[:, -1:]


def information_covariances(angles: np.ndarray, conv: Convention, kappa: np.ndarray, jac: np.ndarray, lam: np.ndarray,
                 axes: np.ndarray, free: np.ndarray,
                 sigma: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(cov (n, 3, 3), stderr (n, 3), cov_tangent (n, 3, 3), combination stderr (n,)).

    Each quantity is a linear function of w near the fit with gradient g; its variance is
    g^T P g over the identified directions (P = sigma^2 sum 1/lam u u^T) and inf when g has a
    component along a free direction. Angle gradients are the rows of J^-1; at the exact lock
    (1 - c^2 <= LOCK_DET) a1 and a3 are free and only a2 (gradient b2) and the combination keep
    finite variances; their cross terms with a1 and a3 are NaN there (undefined)."""
    c, q = lock_cosine(angles[:, 1], conv)
    at_lock = ~(q > LOCK_DET)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        inv_lam = np.where(free, 0.0, 1.0 / lam)
        p_fin = np.einsum("nij,nj,nkj->nik", axes, inv_lam, axes) * (sigma**2)[:, None, None]
        jsafe = np.where(at_lock[:, None, None], np.eye(3), jac)
        grads = np.linalg.inv(jsafe)  # rows: gradients of a1, a2, a3 in w
        grads[:, 1, :] = jac[:, :, 1]  # a2: exactly b2 (also at the lock)
        comb_grad = (jac[:, :, 0] + kappa[:, None] * jac[:, :, 2]) / (1 + np.abs(c))[:, None]
        cov = np.einsum("nai,nij,nbj->nab", grads, p_fin, grads)
        free_axes = np.where(free[:, None, :], axes, 0.0)  # (n, 3, 3): the free directions as columns, else 0
        along = np.einsum("nai,nil->nal", grads, free_axes)
        moved = np.abs(along) > 1e-9 * np.linalg.norm(grads, axis=2, keepdims=True)
        coupling = np.einsum("nal,nbl->nab", np.where(moved, along, 0.0), np.where(moved, along, 0.0))
        cov = np.where(coupling != 0, np.sign(coupling) * np.inf, cov)
        lock_cov = cov.copy()
        lock_cov[:, [0, 2], :] = np.nan
        lock_cov[:, :, [0, 2]] = np.nan
        lock_cov[:, 0, 0] = lock_cov[:, 2, 2] = np.inf
        lock_cov[:, 0, 2] = lock_cov[:, 2, 0] = -kappa * np.inf
        cov = np.where(at_lock[:, None, None], lock_cov, cov)
        stderr = np.sqrt(np.diagonal(cov, axis1=1, axis2=2))
        comb_var = np.einsum("ni,nij,nj->n", comb_grad, p_fin, comb_grad)
        comb_free = (np.abs(np.einsum("ni,nil->nl", comb_grad, free_axes)) > 1e-9).any(1)
        comb_se = np.where(comb_free, np.inf, np.sqrt(comb_var))
        outer = np.einsum("nil,njl->nij", free_axes, free_axes)
        cov_t = p_fin + np.where(np.abs(outer) > 1e-12, np.sign(outer) * np.inf, 0.0)
    return cov, stderr, cov_t, comb_se


def combination(angles: NDArray[np.float64], conv: Convention) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(a1 + kappa a3 wrapped to (-pi, pi], kappa) per row of three-axis angles (n, 3) radians:
    the identifiable combination near the lock and its sign (:func:`eulerlab.ambiguity.identifiable_sign`)."""
    kappa = ambiguity.identifiable_sign(angles[:, 1], conv)
    return ambiguity.wrap(angles[:, 0] + kappa * angles[:, 2]), kappa


def entry_sigma(rss: NDArray[np.float64], dof: int, sigma: ArrayLike | None,
                weights: ArrayLike | None) -> NDArray[np.float64]:
    """(n,) the entry noise of each row: ``sigma`` as given (scalar or (n,)), else estimated from
    the residual sum of squares ``rss`` (n,) over ``dof`` degrees of freedom; divided by
    sqrt(weights) when weights are given (sigma_i = sigma / sqrt(w_i))."""
    n = rss.shape[0]
    sig = np.sqrt(rss / dof) if sigma is None else np.broadcast_to(np.asarray(sigma, dtype=float), (n,)).astype(float)
    if weights is not None:
        sig = sig / np.sqrt(np.broadcast_to(np.asarray(weights, dtype=float), (n,)))
    return sig


def least_squares_result(m: NDArray[np.float64], good: NDArray[np.bool_], status: NDArray[np.object_],
                         conv: Convention, rot: NDArray[np.float64], angles: NDArray[np.float64],
                         codes: NDArray[np.int_], sigma: ArrayLike | None,
                         weights: ArrayLike | None) -> FitResult:
    """The :class:`FitResult` of three-axis least-squares rotations ``rot`` (n, 3, 3) fitted to the
    measured ``m`` (n, 3, 3; the rows not ``good`` replaced by the identity, their ``status`` says
    why) with angles (n, 3) radians and solver result codes (n,): the Fisher uncertainties
    (cov_tangent sigma^2 / 2 I, the angles' covariance in closed form), the lock diagnosis and the
    identifiable combination; NaN in the rows not fitted. Shared by every least-squares path."""
    rss = np.where(good, np.sum((m - rot) ** 2, axis=(1, 2)), np.nan)  # rows not fitted (1e200 R too): NaN
    residual = np.sqrt(rss)
    sig = entry_sigma(rss, 6, sigma, weights)
    cov_t = (sig**2 / 2)[:, None, None] * np.eye(3)
    cov, stderr = angle_covariance(angles, conv, sig)
    dist = ambiguity.lock_distance_matrix(rot, conv)
    comb, kappa = combination(angles, conv)
    comb_se = combination_stderr(angles, conv, sig)
    locked = dist < 3 * sig / math.sqrt(2)
    bad = ~good
    for arr in (angles, stderr, rot, comb, comb_se, dist):
        arr[bad] = np.nan
    cov[bad] = np.nan
    residual[bad] = np.nan
    return FitResult(seq=conv.seq, angles=angles, stderr=stderr, cov=cov, cov_tangent=cov_t, sigma=sig,
                     residual=residual, rotation=rot, converged=(codes == 0) & good, status=status,
                     lock_distance=dist, locked=locked & good, combination=comb, kappa=kappa,
                     combination_stderr=comb_se, result=result_names(codes, good))


def fit_closed_form(m: NDArray[np.float64], good: NDArray[np.bool_], status: NDArray[np.object_], conv: Convention,
                    sigma: ArrayLike | None, weights: ArrayLike | None) -> FitResult:
    """``fit(method="closed-form")`` of the measured (n, 3, 3) ``m`` (rows not ``good`` replaced by
    the identity, so every row has det > 0): the proper projection (as :func:`polar_rotation`),
    decomposed, with :func:`least_squares_result`."""
    rot = polar_rotation(m)
    angles = _rotations.decompose(rot, conv).astype(np.float64, copy=False)
    return least_squares_result(m, good, status, conv, rot, angles, np.zeros(len(m), dtype=int), sigma, weights)
