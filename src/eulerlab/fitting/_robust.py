"""``fit(loss="huber" | "cauchy")``: robust fits of measured matrices.

Each row's rotation minimises c^2 sum rho((R - M)_ij / c) over the tangent vector (the
"bfgs-newton" program of :mod:`._iterative`), from a start that no single bad entry drags
(:func:`robust_start`): Huber first (convex: it converges from there), then Cauchy if asked. The
covariance is the Fisher information with the loss's final weights of the entries (the IRLS
approximation), mapped to the angles through the body Jacobian.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import _rotations, ambiguity, so3
from ..conventions import Convention
from ._closed_form import combination, information_covariances, information_eigen, proper_projection
from ._iterative import solve_robust
from ._jacobian import body_jacobian
from ._losses import ENTRY_MAD, TUNING, loss_weights
from ._results import FitResult, result_names

__all__ = ["SCALE_FLOOR", "SCALE_RTOL", "fit_robust", "robust_start"]

#: ``fit(loss=...)`` without sigma: the concurrent scale is frozen once no row's sigma estimate
#: changes by more than this (relative) between two solves
SCALE_RTOL = 1e-2

#: the smallest scale of a robust fit (entry units): measured matrices exact to rounding give an
#: estimated sigma of ~1e-16, below which the loss would no longer be smooth at any float step
SCALE_FLOOR = 1e-12


def fit_robust(m: NDArray[np.float64], good: NDArray[np.bool_], status: NDArray[np.object_], conv: Convention,
               loss: str, scale: float | None, given: NDArray[np.float64] | None, weights: ArrayLike | None,
               max_steps: int, tol: float, rounds: int = 5) -> FitResult:
    """The robust fit of the measured (n, 3, 3) ``m`` (rows not ``good`` replaced by the identity):
    optimistix on the loss from :func:`robust_start`; Huber first, then Cauchy if asked. Without
    sigma (``given``, (n,) entry units) or ``scale``, sigma is re-estimated from the median
    |entry| of each new residual (M-estimation with concurrent scale) until it changes by less
    than ``SCALE_RTOL`` for every row (at most ``rounds`` solves), then frozen for a last solve;
    ``converged`` is that solve's optimistix result. Every solve is of the whole batch (one
    compiled program per stage, not one per shrinking subset)."""
    n = len(m)
    rot = robust_start(m)

    def sigma_now(r: NDArray[np.float64]) -> NDArray[np.float64]:
        if given is not None:
            return given
        out: NDArray[np.float64] = np.median(np.abs(m - r).reshape(n, 9), axis=1) / ENTRY_MAD
        return out

    def scale_of(sig: NDArray[np.float64], stage: str) -> NDArray[np.float64]:
        c = np.full(n, scale) if scale is not None else TUNING[stage] * sig
        return np.maximum(c, SCALE_FLOOR)  # data exact to rounding: a scale of 0 would make the loss a step

    codes = np.zeros(n, dtype=int)
    sig = sigma_now(rot)
    for stage in ("huber",) if loss == "huber" else ("huber", loss):
        moving = good.copy()  # rows whose sigma estimate is still changing
        for _ in range(rounds if given is None and scale is None else 0):
            # only the rows still moving take the new rotation, so a row's path depends on its own data
            # alone, not on how long the rest of the batch (or a dask chunk) keeps iterating
            w, _code = solve_robust(rot, m, scale_of(sig, stage), stage, max_steps, tol)
            rot = np.where(moving[:, None, None], rot @ so3.exp(w), rot)
            with np.errstate(invalid="ignore", divide="ignore"):
                new = sigma_now(rot)
                still = moving & (np.abs(new - sig) > SCALE_RTOL * sig)
            sig = np.where(still, new, sig)  # a row that settled keeps the scale its rotation was solved at
            moving = still
            if not moving.any():
                break
        w, codes = solve_robust(rot, m, scale_of(sig, stage), stage, max_steps, tol)
        rot = rot @ so3.exp(w)
    c = scale_of(sig, loss)
    if weights is not None and given is None:
        sig = sig / np.sqrt(np.broadcast_to(np.asarray(weights, dtype=float), (n,)))
    lw = loss_weights(np.abs(m - rot) / c[:, None, None], loss)
    # Fisher information with the final weights: J_k = R hat(e_k), info_kl = sum_ij W_ij J_k,ij J_l,ij
    jk = np.einsum("nij,kjl->knil", rot, so3.hat(np.eye(3)))
    info = np.einsum("nij,knij,lnij->nkl", lw, jk, jk)
    lam, axes, free = information_eigen(info, good)
    angles = _rotations.decompose(rot, conv).astype(np.float64, copy=False)
    comb, kappa = combination(angles, conv)
    cov, stderr, cov_t, comb_se = information_covariances(angles, conv, kappa, body_jacobian(angles, conv), lam,
                                                          axes, free, sig)
    rss = np.where(good, np.sum((m - rot) ** 2, axis=(1, 2)), np.nan)
    dist = ambiguity.lock_distance_matrix(rot, conv)
    locked = good & (dist < 3 * stderr[:, 1])
    bad = ~good
    for arr in (angles, stderr, rot, comb, comb_se, dist, cov, cov_t, lw, sig):
        arr[bad] = np.nan
    return FitResult(seq=conv.seq, angles=angles, stderr=stderr, cov=cov, cov_tangent=cov_t, sigma=sig,
                     residual=np.sqrt(rss), rotation=rot, converged=(codes == 0) & good, status=status,
                     lock_distance=dist, locked=locked, combination=comb, kappa=kappa, combination_stderr=comb_se,
                     result=result_names(codes, good), loss_weights=lw)


def robust_start(m: NDArray[np.float64]) -> NDArray[np.float64]:
    """(n, 3, 3): a start for a robust fit of (n, 3, 3) ``m`` that no single bad entry drags: of
    the six rotations built from two columns (or two rows) of M and their cross product,
    projected, the one with the smallest sum of the 7 smallest squared entries of M - R (least
    trimmed squares). A bad entry corrupts one row and one column; some pair avoids both."""
    candidates = []
    for mm in (m, m.transpose(0, 2, 1)):
        for k in range(3):  # rebuild column k from the other two: c_k = c_(k+1) x c_(k+2)
            c = mm.copy()
            c[:, :, k] = np.cross(mm[:, :, (k + 1) % 3], mm[:, :, (k + 2) % 3])
            r = proper_projection(c)
            candidates.append(r if mm is m else r.transpose(0, 2, 1))
    cand = np.stack(candidates, axis=1)  # (n, 6, 3, 3)
    with np.errstate(invalid="ignore"):
        spread = np.sort(((m[:, None] - cand) ** 2).reshape(len(m), 6, 9), axis=2)[:, :, :7].sum(axis=2)
    best = np.argmin(np.where(np.isfinite(spread), spread, np.inf), axis=1)
    out: NDArray[np.float64] = cand[np.arange(len(m)), best]
    return out
