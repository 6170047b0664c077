"""Euler angles from vector observations (Wahba's problem), in closed form with Shuster's covariance.

A sensor measures k directions ``body[i]`` in its own frame whose world directions ``reference[i]``
are known (gravity and the magnetic field for an accelerometer + magnetometer, stars for a star
tracker). The attitude R with ``reference ~ R @ body`` (scipy's ``Rotation.align_vectors(reference,
body)``) minimises sum_i w_i |r_i - R b_i|^2 over SO(3); with the attitude profile matrix
B = sum_i w_i r_i b_i^T that is the proper SVD projection of B (Markley's SVD method), the same
projection :func:`~eulerlab.fitting.fit` uses for measured matrices.

Noise model (Shuster's QUEST model): each measured direction is the true one plus isotropic noise of
sd ``sigma_i = sigma / sqrt(w_i)`` per component (radians, for unit vectors); the component along
the direction carries no information. On R = R_hat exp(hat(w)) the Fisher information of the
body-frame tangent vector w is F = sum_i (I - b_i b_i^T) / sigma_i^2, and its inverse is Shuster's
attitude covariance. It is propagated to the angles by the body-frame Jacobian J = [b1 b2 b3] of the
sequence (columns vee(R^T dR/da_j)): cov_a = J^-1 F^-1 J^-T. Because b2 is orthogonal to b1 and b3
for every Euler sequence, the middle angle's gradient in w is b2 and the identifiable combination
a1 + kappa a3 has gradient (b1 + kappa b3) / (1 + |c|), c = b1 . b3: both stay finite at the lock,
where only a1 and a3 become unidentifiable, as :func:`~eulerlab.fitting.fit` reports.

Degenerate sets are fitted, not refused: when all the (weighted) directions are parallel, the
rotation about them is free (F has a null direction u); every angle whose gradient has a component
along u gets an infinite standard error, and the row's status names the free axis.
"""

from __future__ import annotations

import math
import warnings
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import _args, _dask, _rotations, ambiguity, so3
from ..conventions import Convention, convention
from ._closed_form import FREE_AXIS, combination, information_covariances, information_eigen
from ._jacobian import body_jacobian
from ._losses import LOSSES, RAYLEIGH_MEDIAN, STEP_TOL, TUNING, loss_weights
from ._results import FitResult

__all__ = ["attitude_profile", "directions", "fit_vectors"]


def fit_vectors(
    body: ArrayLike,
    reference: ArrayLike,
    seq: str | Convention,
    *,
    sigma: ArrayLike | None = None,
    weights: ArrayLike | None = None,
    loss: str = "l2",
    scale: float | None = None,
    degrees: bool = False,
) -> FitResult:
    """Fit Euler angles to vector observations: the rotation R with ``reference ~ R @ body``.

    Args:
        body: (k, 3) or (n, k, 3) directions measured in the sensor frame (any nonzero length;
            normalised here), k >= 1 per row; dask arrays (n, k, 3) give a lazy result, one fit per chunk.
        reference: the same shape: the world-frame directions they correspond to.
        seq: a three-axis convention of the angles.
        sigma: direction noise, sd per component of a unit vector (radians; scalar or one per row);
            None: estimated per row from the residuals (sum of w_i |r_i - R b_i|^2 over 2 k - 3
            degrees of freedom; NaN for a row of one vector, where nothing is left to estimate it).
        weights: relative weights of the directions, (k,) or (n, k), finite and >= 0 (sigma_i =
            sigma / sqrt(w_i)); a zero weight drops that direction.
        loss: ``"l2"`` (least squares), or ``"huber"`` / ``"cauchy"`` of the residual norms
            |r_i - R b_i| / sigma_i, solved by iteratively reweighted least squares (each step the
            exact weighted Wahba solution; the final weights are ``loss_weights``). Their covariance
            is Shuster's with those weights (the usual IRLS approximation).
        scale: the robust loss's scale in radians (a number > 0); None: ``TUNING[loss]`` times
            sigma (given, or estimated robustly per row from the median residual of the
            least-squares fit). Ignored for ``"l2"``.
        degrees: return angles, standard errors, covariances and the combination in degrees
            (sigma, cov_tangent and lock_distance stay in radians).

    Returns:
        :class:`~eulerlab.fitting.FitResult` as :func:`~eulerlab.fitting.fit` gives it, with
        ``residual`` the root of sum_i w_i |r_i - R b_i|^2 and ``cov_tangent`` Shuster's covariance
        (+-inf along a free axis). ``status`` per row: "ok"; "underdetermined (...)" for a fitted row
        whose rotation about one axis is free (parallel vectors, one vector); or why the row was not
        fitted ("non-finite", "zero-length vector", "no direction with weight > 0").

    Raises:
        ValueError: mismatched or wrong shapes, a non-real dtype, negative or non-finite weights, a
            bad ``sigma``, ``loss`` or ``seq`` (one- and two-axis sequences are not supported yet).

    Examples:
        >>> import numpy as np, eulerlab
        >>> from eulerlab.fitting import fit_vectors
        >>> reference = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])      # gravity, north (world frame)
        >>> R = eulerlab.compose([0.3, 0.2, -0.1], "ZYX")
        >>> body = reference @ R                                          # what the sensors see: reference ~ R @ body
        >>> fit_vectors(body, reference, "ZYX").angles.round(12).tolist()
        [0.3, 0.2, -0.1]
    """
    if _dask.is_dask(body) or _dask.is_dask(reference):  # lazy, one fit per chunk (eulerlab._dask)
        import dask.array as da

        b, r = da.asarray(body), da.asarray(reference)
        tail = tuple(b.shape[1:])
        lazy: FitResult = _dask.lazy_fit(fit_vectors, {"body": (b, tail), "reference": (r, tail)},
                                         {"sigma": (sigma, 1), "weights": (weights, 2)},
                                         {"seq": seq, "loss": loss, "scale": scale, "degrees": degrees})
        return lazy
    conv = convention(seq)
    if conv.n_axes != 3:
        raise ValueError(f"fit_vectors needs a three-axis sequence, got {conv.seq!r}; fit the rotation with a "
                         "three-axis sequence and read the angles you need from it")
    loss = _args.choice("loss", loss, LOSSES)
    degrees = _args.flag("degrees", degrees)
    b, r, single = directions(body, reference)
    n, k = b.shape[:2]
    w = _weights(weights, n, k)

    finite = np.isfinite(b).all(axis=(1, 2)) & np.isfinite(r).all(axis=(1, 2))
    bu, b_ok = _unit(b)
    ru, r_ok = _unit(r)
    zero = ~(b_ok & r_ok).all(axis=1) & finite
    empty = ~(w > 0).any(axis=1)
    good = finite & ~zero & ~empty
    bu = np.where(good[:, None, None], bu, 0.0)
    ru = np.where(good[:, None, None], ru, 0.0)
    wg = np.where(good[:, None], w, 0.0)
    if scale is not None:
        scale = _args.noise("scale", scale)

    given = _args.positive_values("sigma", sigma, n)
    rot = _wahba(wg, ru, bu, good)
    loss_w = np.where(good[:, None], np.ones_like(wg), np.nan)
    robust_sigma, converged = None, good
    if loss != "l2":
        rot, loss_w, robust_sigma, converged = _reweighted(rot, wg, ru, bu, good, loss, given, scale)
        wg = wg * np.where(good[:, None], loss_w, 0.0)
    resid = ru - np.einsum("nij,nkj->nki", rot, bu)
    rss = np.einsum("nk,nki,nki->n", wg, resid, resid)
    info = np.einsum("nk,ij->nij", wg, np.eye(3)) - np.einsum("nk,nki,nkj->nij", wg, bu, bu)
    lam, axes, free = information_eigen(info, good)  # eigh sorts ascending: only the first can be free
    n_free = free.sum(axis=1)
    used = (wg > 0).sum(axis=1)
    dof = 2 * used - (3 - n_free)
    with np.errstate(invalid="ignore", divide="ignore"):
        if given is not None:
            sig = given.copy()
        elif robust_sigma is not None:  # the residual sum is not a variance estimate under a robust loss
            sig = robust_sigma
        else:
            sig = np.where(dof > 0, np.sqrt(rss / np.maximum(dof, 1)), np.nan)

    angles = _rotations.decompose(rot, conv).astype(np.float64, copy=False)
    jac = body_jacobian(angles, conv)
    comb, kappa = combination(angles, conv)
    cov, stderr, cov_t, comb_se = information_covariances(angles, conv, kappa, jac, lam, axes, free, sig)
    dist = ambiguity.lock_distance_matrix(rot, conv)
    locked = good & (dist < 3 * stderr[:, 1])  # as fit: the data cannot tell R_hat from a locked rotation

    status = np.full(n, "ok", dtype=object)
    for row in np.flatnonzero(good & (n_free > 0)):
        u = np.round(axes[row][:, 0], 6) + 0.0
        status[row] = (f"underdetermined ({'one direction' if used[row] == 1 else 'parallel directions'}): "
                       f"the rotation about {u.tolist()} (sensor frame) is free")
    status[~finite] = "non-finite"
    status[zero] = "zero-length vector"
    status[finite & ~zero & empty] = "no direction with weight > 0"
    bad = ~good
    for arr in (angles, stderr, comb, comb_se, dist):
        arr[bad] = np.nan
    for arr in (rot, cov, cov_t):
        arr[bad] = np.nan
    residual = np.where(good, np.sqrt(rss), np.nan)
    sig = np.where(good, sig, np.nan)
    if degrees:
        to_deg = 180 / math.pi
        angles, stderr, comb, comb_se = angles * to_deg, stderr * to_deg, comb * to_deg, comb_se * to_deg
        cov = cov * to_deg**2
    result = np.where(converged, "successful", np.where(good, "max_steps_reached", "")).astype(object)
    res = FitResult(seq=conv.seq, angles=angles, stderr=stderr, cov=cov, cov_tangent=cov_t, sigma=sig,
                    residual=residual, rotation=rot, converged=converged & good, status=status, lock_distance=dist,
                    locked=locked, combination=comb, kappa=kappa, combination_stderr=comb_se, result=result,
                    loss_weights=loss_w)
    return res.first() if single else res


def attitude_profile(body: ArrayLike, reference: ArrayLike, weights: ArrayLike | None = None) -> NDArray[np.float64]:
    """B = sum_i w_i r_i b_i^T (3, 3) of one set of directions (k, 3) (normalised here), the matrix
    whose proper projection is the attitude and that the matrix-Fisher likelihood is built on.

    Raises:
        ValueError: bad shapes or weights (as :func:`fit_vectors`), non-finite or zero-length
            directions, no direction with weight > 0, or directions that leave a rotation free.
    """
    b, r, single = directions(body, reference)
    if not single:
        raise ValueError(f"one set of directions (k, 3) is expected here, got shape {b.shape}; "
                         "loop over the rows of a batch")
    w = _weights(weights, 1, b.shape[1])[0]
    (bu,), (b_ok,) = _unit(b)
    (ru,), (r_ok,) = _unit(r)
    for name, ok, arr in (("body", b_ok, b[0]), ("reference", r_ok, r[0])):
        if not ok.all():
            i = int(np.argmin(ok))
            raise ValueError(f"{name}[{i}] = {arr[i].tolist()} is not a direction: expected a finite nonzero vector")
    if not (w > 0).any():
        raise ValueError("every direction has weight 0: nothing is observed")
    info = w.sum() * np.eye(3) - np.einsum("k,ki,kj->ij", w, bu, bu)
    lam = np.linalg.eigvalsh(info)
    if lam[0] <= FREE_AXIS * lam[-1]:
        raise ValueError("the directions are all parallel: the rotation about them is free and the posterior is "
                         "improper; add a direction that is not parallel (fit_vectors reports such sets instead)")
    out: np.ndarray = np.einsum("k,ki,kj->ij", w, ru, bu)
    return out


def _unit(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(unit vectors, ok) of (..., 3) ``v``: each divided by its largest component first, so that
    1e-300 and 1e300 long vectors neither underflow nor overflow; ok is False (and the vector 0)
    for a zero, NaN or inf vector."""
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        scale = np.max(np.abs(v), axis=-1, keepdims=True)
        ok = (np.isfinite(scale) & (scale > 0))[..., 0]
        scaled = np.where(ok[..., None], v / np.where(ok[..., None], scale, 1.0), 0.0)
        norm = np.linalg.norm(scaled, axis=-1, keepdims=True)
        return np.where(ok[..., None], scaled / np.where(ok[..., None], norm, 1.0), 0.0), ok


def _wahba(w: np.ndarray, ru: np.ndarray, bu: np.ndarray, good: np.ndarray) -> np.ndarray:
    """(n, 3, 3): argmin sum_i w_i |r_i - R b_i|^2 over SO(3), the proper projection of the attitude
    profile matrix sum_i w_i r_i b_i^T (identity for rows not fitted)."""
    profile = np.einsum("nk,nki,nkj->nij", w, ru, bu)
    out: np.ndarray = so3.project(np.where(good[:, None, None], profile, np.eye(3)))
    return out


def _reweighted(rot: np.ndarray, w: np.ndarray, ru: np.ndarray, bu: np.ndarray, good: np.ndarray, loss: str,
                sigma: np.ndarray | None, scale: float | None,
                max_steps: int = 200) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Iteratively reweighted Wahba fits for a robust ``loss``, from the least-squares ``rot``:
    (rotation, the loss's weight per direction, the robust sigma estimate, converged) per row.

    The standardised residual of direction i is u_i = |r_i - R b_i| sqrt(w_i) / c, c the scale;
    Huber's weight is min(1, 1 / u), Cauchy's 1 / (1 + u^2). Each step solves the weighted problem
    exactly, for the rows still moving: a row stops when its rotation moves by at most
    ``STEP_TOL``; one still moving after ``max_steps`` is reported as not converged."""
    rot, lw = rot.copy(), np.ones_like(w)
    converged = good.copy()
    # Huber first (convex: it converges from the least-squares start), then the loss asked for;
    # without sigma the scale follows the current fit's median residual (M-estimation with
    # concurrent scale), so the outliers of the least-squares start do not inflate it.
    for stage in ("huber", loss) if loss != "huber" else ("huber",):
        rows = np.flatnonzero(good)
        for _ in range(max_steps):
            if rows.size == 0:
                break
            wr, rr, br = w[rows], ru[rows], bu[rows]
            e = _residual_norms(rot[rows], wr, rr, br)
            sig = _median_sigma(e, wr) if sigma is None else sigma[rows]
            c = np.full(rows.size, scale) if scale is not None else TUNING[stage] * sig
            u = e / np.where(c > 0, c, np.finfo(float).tiny)[:, None]  # an exact fit: residuals 0, weights 1
            lw[rows] = loss_weights(u, stage)
            new = _wahba(wr * lw[rows], rr, br, np.ones(rows.size, dtype=bool))
            moving = np.max(np.abs(new - rot[rows]), axis=(1, 2)) > STEP_TOL
            rot[rows] = new
            rows = rows[moving]
        converged[rows] = False
    with np.errstate(invalid="ignore"):
        final = _median_sigma(_residual_norms(rot, w, ru, bu), w)
    return rot, np.where(good[:, None], lw, np.nan), np.where(good, final, np.nan), converged


def _residual_norms(rot: np.ndarray, w: np.ndarray, ru: np.ndarray, bu: np.ndarray) -> np.ndarray:
    """(n, k): |r_i - R b_i| sqrt(w_i), the residuals in units of the base sigma."""
    out: np.ndarray = np.linalg.norm(ru - np.einsum("nij,nkj->nki", rot, bu), axis=2) * np.sqrt(w)
    return out


def _median_sigma(e: np.ndarray, w: np.ndarray) -> np.ndarray:
    """(n,): sigma from the median residual norm of the directions with weight > 0 (a 2-D
    isotropic error's norm is Rayleigh distributed, median sigma sqrt(2 ln 2))."""
    with np.errstate(invalid="ignore"), warnings.catch_warnings():
        warnings.filterwarnings("ignore", "All-NaN slice", RuntimeWarning)  # rows not fitted: NaN, flagged in status
        return np.nanmedian(np.where(w > 0, e, np.nan), axis=1) / RAYLEIGH_MEDIAN


def directions(body: ArrayLike, reference: ArrayLike) -> tuple[np.ndarray, np.ndarray, bool]:
    """(n, k, 3) float64 body and reference directions, and whether one set (k, 3) was given
    (ValueError naming the argument for a bad shape or dtype, or no direction per row)."""
    b = _args.real_array("body", body, (3,), ndim=(2, 3)).astype(np.float64, copy=False)
    r = _args.real_array("reference", reference, (3,), ndim=(2, 3)).astype(np.float64, copy=False)
    if b.shape != r.shape:
        raise ValueError(f"body and reference must have the same shape ((k, 3) or (n, k, 3)), got {b.shape} "
                         f"and {r.shape}")
    if b.shape[-2] == 0:
        raise ValueError(f"body must hold at least one direction per row, got shape {b.shape}")
    single = b.ndim == 2
    return (b[None], r[None], True) if single else (b, r, False)


def _weights(weights: Any, n: int, k: int) -> np.ndarray:
    """(n, k) weights >= 0 from None, (k,) or (n, k); ValueError naming the first bad one."""
    if weights is None:
        return np.ones((n, k))
    w = _args.real_array("weights", weights).astype(np.float64, copy=False)
    if w.shape not in ((k,), (n, k)):
        raise ValueError(f"weights must have shape ({k},) or ({n}, {k}) (one per direction), got {w.shape}")
    bad = ~(np.isfinite(w) & (w >= 0))
    if bad.any():
        idx = np.unravel_index(int(np.argmax(bad)), w.shape)
        raise ValueError(f"weights[{', '.join(map(str, idx))}] must be a finite number >= 0, got {float(w[idx])!r}")
    return np.broadcast_to(w, (n, k)).copy()
