"""Robust losses shared by :func:`~eulerlab.fitting.fit` and :func:`~eulerlab.fitting.fit_vectors`.

A loss rho of the standardised residual u = e / c (c the scale) replaces u^2 / 2:

* Huber: rho(u) = u^2 / 2 for |u| <= 1, |u| - 1/2 beyond (convex; outliers count linearly);
* Cauchy: rho(u) = log(1 + u^2) / 2 (redescending: far outliers count almost nothing).

Two ways to minimise sum rho(u_i) are used. ``fit_vectors`` reweights: each step solves the weighted
least-squares problem exactly (Wahba in closed form) with the weights psi(u) / u = rho'(u) / u
(:func:`loss_weights`). ``fit`` has no closed form for weighted entries, so it minimises
c^2 sum rho(e_ij / c) over the tangent vector with optimistix (:func:`rho`): BFGS to get close, then
Newton on the gradient (exact jax Hessian) to converge quadratically. Gauss–Newton on the square
roots of rho (or reweighting) converges only linearly here: the outliers' residuals do not vanish
(measured on 2,000 matrices with one entry off by 5 to 12 sigma: 3% of the rows unconverged after
64 Gauss–Newton steps at tol 1e-10; BFGS + Newton: every row, |gradient| <= 3e-16).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

__all__ = ["ENTRY_MAD", "LOSSES", "RAYLEIGH_MEDIAN", "STEP_TOL", "TUNING", "loss_weights", "rho"]

#: ``loss=...``: least squares, or a robust loss of the standardised residuals
LOSSES = ("l2", "huber", "cauchy")
#: the default scale of a robust loss, in units of sigma: the classical 95%-efficiency constants
TUNING = {"huber": 1.345, "cauchy": 2.385}
#: the median of the norm of a 2-D isotropic Gaussian error of sd 1 per component (Rayleigh):
#: sigma of vector observations from their median residual norm
RAYLEIGH_MEDIAN = math.sqrt(2 * math.log(2))
#: sigma of measured matrices from the median |entry| of M - R_hat: the 9 entries of the residual
#: of a fitted rotation carry 6 of the 9 degrees of freedom (variance 2/3 sigma^2 each), and the
#: median of |N(0, 1)| is 0.6745
ENTRY_MAD = 0.6744897501960817 * math.sqrt(2 / 3)
#: a reweighted fit has converged when no entry of its rotation moves by more than this
STEP_TOL = 1e-12


def loss_weights(u: np.ndarray, loss: str) -> np.ndarray:
    """psi(u) / u of the standardised residuals ``u`` (>= 0, any shape): the IRLS weights, in (0, 1]
    (1 at u = 0: an exact fit keeps full weight)."""
    if loss == "huber":
        out: np.ndarray = np.minimum(1.0, 1 / np.maximum(u, 1e-300))
        return out
    if loss == "cauchy":
        with np.errstate(over="ignore"):  # u^2 = inf: weight 0
            weights: np.ndarray = 1 / (1 + u * u)
            return weights
    return np.ones_like(u)


def rho(xp: Any, u: Any, loss: str) -> Any:
    """The loss rho(u) elementwise in the array namespace ``xp`` (numpy or jax.numpy); u^2 / 2 for
    "l2". Its jax derivatives are exact (psi = rho', and rho'' = 0 in Huber's linear part)."""
    a = xp.abs(u)
    if loss == "huber":
        return xp.where(a <= 1, u * u / 2, a - 0.5)
    if loss == "cauchy":
        return xp.log1p(u * u) / 2
    return u * u / 2
