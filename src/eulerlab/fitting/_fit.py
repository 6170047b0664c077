"""Euler angles from noisy measured rotation matrices: least squares on SO(3), :func:`fit`.

:func:`fit` checks its arguments and the rows, and hands the rows that can be fitted to one path:

* three-axis sequences (``method="auto"``): the minimiser of sum |R - M|^2 over SO(3) is the
  proper SVD projection (the MLE under i.i.d. Gaussian entry noise), in closed form, batched in
  numpy (:mod:`._closed_form`: no jax, nothing to compile);
* ``method="iterative"``: the same problem solved numerically with optimistix, and the one- and
  two-axis families fitted in angle space (:mod:`._iterative`);
* ``bounds``: one nlopt search per matrix (:mod:`._search`);
* ``loss="huber" | "cauchy"``: the robust fits (:mod:`._robust`).

The least-squares paths share the uncertainties: the Fisher information (2 / sigma^2) I in the
tangent space, mapped to the angles through the body-frame Jacobian B of compose (cov_a = sigma^2
/ 2 (B^T B)^-1, in closed form; at the exact lock only a1 and a3 get infinite variances); near the
lock the identifiable combination ``a1 + kappa a3`` keeps a finite standard error.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

from .. import _args, _dask
from ..conventions import Convention, convention
from ._closed_form import entry_sigma, fit_closed_form
from ._iterative import fit_family, fit_iterative
from ._losses import LOSSES
from ._measured import measured_matrices, row_status
from ._results import FitResult
from ._robust import fit_robust
from ._search import fit_bounded

__all__ = ["METHODS", "fit"]

#: ``fit(method=...)``: "auto" (closed form where it is the same problem, else iterative),
#: "closed-form" (three axes, no bounds; else ValueError), "iterative" (optimistix everywhere)
METHODS = ("auto", "closed-form", "iterative")


def fit(
    matrices: ArrayLike,
    seq: str | Convention,
    *,
    sigma: ArrayLike | None = None,
    weights: ArrayLike | None = None,
    bounds: Sequence[tuple[float, float]] | None = None,
    method: str = "auto",
    loss: str = "l2",
    scale: float | None = None,
    max_steps: int = 64,
    tol: float = 1e-13,
) -> FitResult:
    """Fit Euler angles to measured rotation matrices by least squares on SO(3).

    Args:
        matrices: (3, 3) or (n, 3, 3) measured matrices (noisy, not exactly orthogonal); a dask array
            (n, 3, 3) gives a lazy result, one fit per chunk (:meth:`FitResult.compute`).
        seq: the convention of the angles.
        sigma: entry noise (scalar or one per matrix); None: estimated per matrix from the residual
            (sum of squares / degrees of freedom, 6 for three axes).
        weights: optional relative weights per matrix (sigma_i = sigma / sqrt(w_i)); each matrix is
            fitted on its own, so weights scale its uncertainties, not its solution.
        bounds: optional per-angle (lo, hi) radians (a gimbal's limits): each matrix is then fitted
            by :func:`eulerlab.fitting.search` (nlopt, one matrix at a time); standard errors are
            those of the unconstrained curvature at the bounded solution.
        method: one of :data:`METHODS`. "auto" (default): three-axis fits without ``bounds`` in
            closed form (the SVD projection, numpy, nothing compiled), the rest iteratively;
            "closed-form": insist on it (ValueError for fewer axes or with ``bounds``);
            "iterative": the optimistix solver (jax, compiled once per size class).
        loss: ``"l2"`` (least squares, the MLE under Gaussian entry noise), or ``"huber"`` /
            ``"cauchy"`` of the entries of M - R over the scale: a few corrupted entries of a
            matrix (a glitched channel) do not drag the fit. Solved with the iterative solver
            (optimistix, three-axis sequences, no ``bounds``) from the least-squares rotation,
            Cauchy after Huber; the final weight of each entry is ``loss_weights`` (B, 3, 3) and
            the covariance is the Fisher information with those weights (the IRLS approximation).
        scale: the robust loss's scale (entry units, a number > 0); None: ``TUNING[loss]`` times
            sigma (given, or estimated per matrix from the median |entry| of the residual,
            re-estimated until the fit stops moving). Ignored for ``"l2"``.
        max_steps: the iterative path's step limit, an integer >= 1 (checked always, used only there).
        tol: the iterative path's optimistix rtol = atol, a finite number > 0 (checked always, used
            only there).

    Returns:
        :class:`FitResult`. Rows that are not finite, reflections, or far from any rotation are
        not fitted (NaN, with the reason in ``status``); the rest of the batch is. Huge finite
        entries (1e200 R) are "far from a rotation" (not rescaled: a measured rotation's entries
        are at most 1 plus noise).

    Raises:
        ValueError: a wrong shape ((3, 3) or (n, 3, 3) only; reshape other batches to (-1, 3, 3)),
            a non-real dtype, or a bad ``sigma``, ``weights``, ``method``, ``max_steps``, ``tol``
            or ``bounds``, ``loss`` or ``scale``, or ``method="closed-form"`` where it does not apply
            (fewer axes, ``bounds``, a robust loss).

    Examples:
        >>> import numpy as np, eulerlab
        >>> from eulerlab.fitting import fit
        >>> noise = 0.01 * np.random.default_rng(0).standard_normal((3, 3))
        >>> noisy = eulerlab.compose([0.3, 1.2, -0.5], "ZYX") + noise
        >>> res = fit(noisy, "ZYX", sigma=0.01)
        >>> res.angles.round(3).tolist(), res.stderr.round(4).tolist()
        ([0.307, 1.203, -0.494], [0.0197, 0.0071, 0.0197])
    """
    if _dask.is_dask(matrices):  # lazy, one fit per chunk (eulerlab._dask): the fields are dask arrays
        lazy: FitResult = _dask.lazy_fit(fit, {"matrices": (matrices, (3, 3))},
                                         {"sigma": (sigma, 1), "weights": (weights, 1)},
                                         {"seq": seq, "bounds": bounds, "method": method, "loss": loss,
                                          "scale": scale, "max_steps": max_steps, "tol": tol})
        return lazy
    conv = convention(seq)
    method = _args.choice("method", method, METHODS)
    loss = _args.choice("loss", loss, LOSSES)
    if scale is not None:
        scale = _args.noise("scale", scale)
    m = measured_matrices("matrices", matrices, single=False)
    single = m.ndim == 2
    m = m.reshape(-1, 3, 3)
    for name, value in (("sigma", sigma), ("weights", weights)):
        _args.positive_values(name, value, len(m))
    max_steps = _args.count("max_steps", max_steps)
    tol = _args.tolerance("tol", tol, zero=False)
    if loss != "l2" and (conv.n_axes < 3 or bounds is not None):
        why = f"{conv.seq!r} has {conv.n_axes} axes" if conv.n_axes < 3 else "bounds are given"
        raise ValueError(f"loss={loss!r} needs a three-axis sequence and no bounds, but {why}; fit the rotation "
                         "with a three-axis sequence and read the angles you need from it, or use loss='l2'")
    closed = method != "iterative" and conv.n_axes == 3 and bounds is None and loss == "l2"
    if method == "closed-form" and not closed:
        why = (f"{conv.seq!r} has {conv.n_axes} axes" if conv.n_axes < 3 else "bounds are given"
               if bounds is not None else f"loss={loss!r} is iterative")
        raise ValueError(f"method='closed-form' needs a three-axis sequence, no bounds and loss='l2', but {why}; "
                         "use method='auto' or 'iterative'")
    status = row_status(m)
    good = status == "ok"
    mg = np.where(good[:, None, None], m, np.eye(3))
    if loss != "l2":
        given = None if sigma is None else entry_sigma(np.zeros(len(m)), 6, sigma, weights)
        res = fit_robust(mg, good, status, conv, loss, scale, given, weights, max_steps, tol)
    elif conv.n_axes < 3:
        res = fit_family(mg, good, status, conv, sigma, weights, max_steps, tol)
    elif closed:
        res = fit_closed_form(mg, good, status, conv, sigma, weights)
    elif bounds is None:
        res = fit_iterative(mg, good, status, conv, sigma, weights, max_steps, tol)
    else:
        res = fit_bounded(mg, good, status, conv, bounds, sigma, weights)
    return res.first() if single else res
