"""Fitting Euler angles to measured quaternions: the maximum-likelihood rotation and its covariance.

Noise model: a measured quaternion is q_m = q + e, e ~ N(0, sigma^2 I_4) per component (an
estimator's or a sensor's quaternion output, before or after its normalisation). Of e, the radial
part (along q) changes only the norm; the tangent part e_t (3 dimensions, orthogonal to q) is the
rotation error: q_m / |q_m| = q (1, w / 2) to first order with w = 2 vec(q* e_t) in the body frame,
so w ~ N(0, 4 sigma^2 I_3).

Solution: the likelihood of one quaternion is maximal at its own rotation, so R_hat = R(q_m / |q_m|)
(either sign: q and -q are one rotation); no solver runs. Curvature: the Fisher information of w
is I_3 / (4 sigma^2), so cov_tangent = 4 sigma^2 I_3, the Cramér-Rao bound, which is what
:func:`~eulerlab.fitting.fit` reports for matrices with entry noise sigma_m when sigma_m^2 / 2 =
4 sigma^2: the angles' covariance, the lock diagnosis and the identifiable combination are then
:func:`~._closed_form.least_squares_result`'s, with that equivalent entry noise.

sigma: given (the component noise), or estimated from the norms, whose deviation from 1 is the
radial part of e (one degree of freedom a row; pooled over the batch): E (|q_m| - 1)^2 = sigma^2
to first order. Normalised quaternions carry no such information (norms within 1e-6 of 1: float32
storage leaves 2e-7), and then sigma must be given.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import _args, _dask, _rotations
from .._readings import LAYOUTS
from ..conventions import Convention, convention
from ._closed_form import least_squares_result
from ._posterior import posterior
from ._results import FitResult, PosteriorResult

if TYPE_CHECKING:
    from .._typing import DaskArray

__all__ = ["LARGEST_SIGMA", "LAYOUTS", "NORM_SAYS_NOTHING", "UNIT_NORM_TOL", "deviation_squares", "fit_quaternions",
           "lazy_norm_sums", "norm_deviations", "posterior_quaternions", "quaternion_norms", "quaternion_status",
           "unit_quaternions"]

#: quaternions whose norms are all within this of 1 were normalised (float32 storage, a ULog's, leaves
#: up to 2e-7): their norms say nothing of sigma
UNIT_NORM_TOL = 1e-6
#: the largest component noise the norms may give: above it no noise gives them (norms of 1e13 and more)
LARGEST_SIGMA = 1e12
#: where a norm's deviation from 1 is clipped before it is squared (:func:`deviation_squares`): far
#: above any pooled sigma that is accepted, far below a square that overflows
NORM_SAYS_NOTHING = 1e100
#: cov_tangent = 4 sigma^2 I is fit's sigma_m^2 / 2 I with sigma_m = sqrt(8) sigma
_ENTRY_PER_COMPONENT = math.sqrt(8.0)


def _scaled(q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(n, 4) finite quaternions divided by their (n,) largest absolute components (the zero
    quaternion left zero), their norms after it (1 to 2; 0 for the zero quaternion), and those
    components."""
    scale = np.max(np.abs(q), axis=1)
    scaled = q / np.where(scale > 0, scale, 1.0)[:, None]
    return scaled, np.linalg.norm(scaled, axis=1), scale


def quaternion_norms(q: np.ndarray) -> np.ndarray:
    """(n,) norms of (n, 4) finite quaternions, scaled by their largest component first so that
    norms from 1e-300 to 1e300 neither underflow nor overflow (0 for the zero quaternion); inf where
    the norm is past the float range (components near 1.8e308), without a warning."""
    _, norms, scale = _scaled(q)
    with np.errstate(over="ignore"):
        out: np.ndarray = norms * scale
    return out


def unit_quaternions(q: np.ndarray) -> np.ndarray:
    """(n, 4) finite quaternions divided by their norms through their largest component, so that any
    finite nonzero quaternion, 1e308 components too, gives a unit one (the zero quaternion stays zero)."""
    scaled, norms, _ = _scaled(q)
    return scaled / np.where(norms > 0, norms, 1.0)[:, None]


def quaternion_status(q: np.ndarray) -> np.ndarray:
    """(n,) object: ``"ok"`` for each of the (n, 4) quaternions that is fitted (and enters a series'
    smoothing window: finite and nonzero), else why not (``"zero (no rotation)"``, ``"non-finite"``)."""
    finite = np.isfinite(q).all(axis=1)
    status = np.full(len(q), "ok", dtype=object)  # masked writes: 0.10 s for 1e6 rows, where nested np.where took 0.15
    status[~finite] = "non-finite"
    status[finite & ~(np.abs(q).max(axis=1) > 0)] = "zero (no rotation)"
    return status


def norm_deviations(q: np.ndarray, good: np.ndarray | None = None) -> np.ndarray:
    """(n,) |q| - 1 of the ``good`` rows of (n, 4) quaternions (default: those of
    :func:`quaternion_status`), NaN for the others."""
    good = quaternion_status(q) == "ok" if good is None else good
    return np.where(good, quaternion_norms(np.where(good[:, None], q, 1.0)) - 1.0, np.nan)


def deviation_squares(dev: np.ndarray) -> np.ndarray:
    """(n,) the squares of the norms' deviations ``dev`` from 1 that sigma pools, 0 for NaN (a row not
    fitted). |dev| is clipped at :data:`NORM_SAYS_NOTHING` first, so that neither a square nor a sum of
    them over any batch overflows (a norm of 1e300 made ``dev ** 2`` warn of an overflow, in dask's
    threads too, where ``np.errstate`` does not reach); a clipped batch pools above
    :data:`LARGEST_SIGMA` all the same, which no noise gives."""
    d = np.minimum(np.abs(np.where(np.isnan(dev), 0.0, dev)), NORM_SAYS_NOTHING)
    return d * d


def fit_quaternions(
    quats: ArrayLike,
    seq: str | Convention,
    *,
    layout: str = "wxyz",
    sigma: ArrayLike | None = None,
    weights: ArrayLike | None = None,
) -> FitResult:
    """Fit Euler angles to measured quaternions (the maximum-likelihood rotation of each, with its
    Cramér-Rao covariance): the same result, standard errors and lock diagnosis as
    :func:`~eulerlab.fitting.fit` (see the module for the noise model).

    Args:
        quats: (4,) or (n, 4) measured quaternions, Hamilton's, any nonzero norm (normalised here;
            q and -q are one rotation); a dask array (n, 4) gives a result of dask arrays, one fit
            per chunk (with ``sigma=None`` the norms are pooled over the whole array first: one
            pass over it before the lazy fit).
        seq: the convention of the angles (three axes).
        layout: the order of the components, ``"wxyz"`` (default) or ``"xyzw"``.
        sigma: the noise of each component (scalar or one per quaternion; 1e-3 is a rotation error
            of about 2e-3 rad per axis); None: estimated from the norms' deviation from 1, pooled
            over the batch (unit quaternions carry none: then it must be given).
        weights: optional relative weights per quaternion (sigma_i = sigma / sqrt(w_i)).

    Returns:
        :class:`~eulerlab.fitting.FitResult` with ``sigma`` the component noise used and
        ``residual`` | |q| - 1 |. Rows that are not finite or zero are not fitted (NaN, with the
        reason in ``status``); the rest of the batch is (a batch with no row to fit has ``sigma``
        NaN where it was to be estimated).

    Raises:
        ValueError: a wrong shape ((4,) or (n, 4)), a non-real dtype, an unknown ``layout``, a
            sequence of fewer than three axes, a bad ``sigma`` or ``weights``, or ``sigma=None`` with
            unit quaternions.

    Examples:
        >>> import numpy as np, eulerlab
        >>> from eulerlab.fitting import fit_quaternions
        >>> q = eulerlab.compose_quaternion([0.3, 1.2, -0.5], "ZYX", scalar_first=True)
        >>> noisy = q + 1e-3 * np.random.default_rng(0).standard_normal(4)
        >>> res = fit_quaternions(noisy, "ZYX", sigma=1e-3)
        >>> res.angles.round(3).tolist(), res.stderr.round(4).tolist()
        ([0.3, 1.201, -0.5], [0.0055, 0.002, 0.0055])
    """
    conv = convention(seq)
    if conv.n_axes != 3:
        raise ValueError(f"fit_quaternions fits three-axis sequences; {conv.seq!r} has {conv.n_axes} axes (a "
                         "quaternion is any rotation: fit a three-axis sequence and read the angles you need)")
    layout = _args.choice("layout", layout, LAYOUTS)
    if _dask.is_dask(quats):  # lazy, one fit per chunk (eulerlab._dask): the fields are dask arrays
        q_rows = _dask.rows_of(quats, "quats", (4,))
        for name, value in (("sigma", sigma), ("weights", weights)):  # refused before any work
            if not _dask.is_dask(value):
                _args.positive_values(name, value, int(q_rows.shape[0]))
        lazy: FitResult = _dask.lazy_fit(fit_quaternions, {"quats": (q_rows, (4,))},
                                         {"sigma": (_lazy_pooled_sigma(q_rows) if sigma is None else sigma, 1),
                                          "weights": (weights, 1)},
                                         {"seq": seq, "layout": layout})
        return lazy
    given = _args.real_array("quats", quats, (4,), ndim=(1, 2)).astype(np.float64, copy=False)
    single = given.ndim == 1
    q = given.reshape(-1, 4)
    q = q[:, [1, 2, 3, 0]] if layout == "wxyz" else q  # (x, y, z, w), as eulerlab's core reads them
    for name, value in (("sigma", sigma), ("weights", weights)):
        _args.positive_values(name, value, len(q))
    status = quaternion_status(q)
    good = status == "ok"
    qg = np.where(good[:, None], q, [0.0, 0.0, 0.0, 1.0])
    norm = quaternion_norms(qg)
    if sigma is None:  # a batch with nothing to fit (every row not finite or zero) needs no noise
        sigma = _pooled_sigma(norm[good]) if good.any() else math.nan
    rot: NDArray[np.float64] = _rotations.quaternion_to_matrix(qg).astype(np.float64, copy=False)
    angles = _rotations.decompose(rot, conv).astype(np.float64, copy=False)
    entry = np.broadcast_to(np.asarray(sigma, dtype=float), (len(q),)) * _ENTRY_PER_COMPONENT
    res = least_squares_result(rot, good, status, conv, rot, angles, np.zeros(len(q), dtype=int), entry, weights)
    residual = np.where(good, np.abs(norm - 1.0), np.nan)
    res = dataclasses.replace(res, sigma=res.sigma / _ENTRY_PER_COMPONENT, residual=residual)
    return res.first() if single else res


def _pooled_sigma(norms: np.ndarray) -> float:
    """The component noise the norms' deviation from 1 gives (pooled RMS) of one or more norms."""
    pooled = math.sqrt(float(np.mean(deviation_squares(norms - 1.0))))
    return _checked_sigma(pooled, float(np.max(np.abs(norms - 1.0))), float(norms.min()), float(norms.max()))


def _checked_sigma(pooled: float, deviation: float, smallest: float, largest: float) -> float:
    """``pooled``, the RMS of the norms' deviations from 1, as sigma; ValueError where the norms
    (their largest ``deviation`` from 1, ``smallest`` and ``largest``) are all unit (normalised
    quaternions say nothing of their noise) or no noise gives them."""
    if deviation <= UNIT_NORM_TOL:
        raise ValueError("sigma=None estimates the noise from the quaternions' norms, but they are unit (to "
                         f"{UNIT_NORM_TOL:g}): normalised quaternions carry no noise estimate; pass sigma, the noise "
                         "of each component (e.g. sigma=1e-3)")
    if not 0 < pooled <= LARGEST_SIGMA:
        raise ValueError(f"sigma=None estimates the noise from the quaternions' norms, which are {smallest:.3g} to "
                         f"{largest:.3g}: no component noise gives those; pass sigma, the noise of each component")
    return pooled


def _lazy_pooled_sigma(q: DaskArray) -> float | None:
    """The sigma the norms of the dask array ``q`` (n, 4) give, pooled over all its rows as the
    numpy path pools them (one pass over the array, reductions only: sums in another order, so
    equal to the numpy path's to a few ulps); None where no row is fitted."""
    import dask

    count, square, smallest, largest = dask.compute(*lazy_norm_sums(q))
    if not count:
        return None
    pooled = math.sqrt(float(square) / int(count))
    return _checked_sigma(pooled, max(-float(smallest), float(largest)), 1.0 + float(smallest), 1.0 + float(largest))


def lazy_norm_sums(q: DaskArray) -> tuple[DaskArray, DaskArray, DaskArray, DaskArray]:
    """What sigma=None pools from the dask array ``q`` (n, 4), as lazy reductions for one
    ``dask.compute`` with whatever else the caller needs of the same pass: the count of the fitted
    rows, the sum of their :func:`deviation_squares`, and the smallest and largest |q| - 1 among them
    (inf and -inf where none is fitted)."""
    import dask.array as da

    dev = da.map_blocks(norm_deviations, q, drop_axis=1, dtype=np.float64, meta=np.empty((0,), dtype=np.float64))
    ok = ~da.isnan(dev)
    return (ok.sum(), da.map_blocks(deviation_squares, dev, dtype=np.float64).sum(),
            da.where(ok, dev, np.inf).min(), da.where(ok, dev, -np.inf).max())


def posterior_quaternions(
    quats: ArrayLike,
    seq: str | Convention,
    *,
    sigma: float,
    layout: str = "wxyz",
    prior: str | Callable[[np.ndarray], np.ndarray] = "haar",
    log_prior: Callable[[np.ndarray], np.ndarray] | None = None,
    n_samples: int = 20_000,
    n_walkers: int = 32,
    burn: int = 200,
    seed: int | None = None,
    progress: Callable[[int, int], None] | None = None,
    target_ess: float = 2000.0,
    max_seconds: float = 60.0,
    method: str = "emcee",
) -> PosteriorResult:
    """The posterior of the angles of one rotation measured as one or several noisy quaternions.

    Likelihood: with component noise sigma the quaternions' density about the rotation q is, to
    the noise model's order, Bingham's exp(sum_i (q_i . q)^2 / (2 sigma^2)) (the same for q_i and -q_i).
    As tr(R(q_i)^T R(q)) = 4 (q_i . q)^2 - 1 this is exp(tr(M^T R) / sigma_m^2) with M the mean of the
    rotations R(q_i / |q_i|) and sigma_m^2 = 8 sigma^2 / n: the matrix-Fisher posterior that
    :func:`~eulerlab.fitting.posterior` samples, to which every argument but ``quats`` and
    ``layout`` goes unchanged.

    Args:
        quats: (4,) or (n, 4) quaternions of the one rotation, any nonzero norms and signs.
        seq: a three-axis sequence.
        sigma: the noise of each component (a number > 0).
        layout: the order of the components, ``"wxyz"`` (default) or ``"xyzw"``.
        prior: as :func:`~eulerlab.fitting.posterior` (so are the arguments below).
        log_prior: the log of the prior density, instead of ``prior``.
        n_samples: the least samples kept.
        n_walkers: emcee walkers.
        burn: steps per walker discarded.
        seed: None or an integer >= 0.
        progress: called as ``progress(steps_done, steps_planned)``.
        target_ess: the effective sample size to reach.
        max_seconds: the wall-time limit of the rounds.
        method: ``"emcee"`` or ``"exact"``.

    Returns:
        A :class:`~eulerlab.fitting.PosteriorResult`, as :func:`~eulerlab.fitting.posterior` gives it.

    Raises:
        ValueError: a wrong shape, an unknown ``layout``, a zero or non-finite quaternion, quaternions
            so spread that their mean rotation is far from one (as ``posterior`` refuses), or a bad
            argument of ``posterior``.
        MissingLibrary: ``method="emcee"`` without emcee (the ``fit`` extra).

    Examples:
        >>> import numpy as np, eulerlab
        >>> from eulerlab.fitting import posterior_quaternions
        >>> q = eulerlab.compose_quaternion([0.4, 1.5678, -0.7], "ZYX", scalar_first=True)   # 0.003 from the lock
        >>> noisy = q + 2e-3 * np.random.default_rng(1).standard_normal((5, 4))
        >>> post = posterior_quaternions(noisy, "ZYX", sigma=2e-3, method="exact", n_samples=4000, seed=0)
        >>> post.samples.shape, post.summary()["identifiable"]["combination"]
        ((4000, 3), 'a1 - a3')
    """
    layout = _args.choice("layout", layout, LAYOUTS)
    q = _args.real_array("quats", quats, (4,), ndim=(1, 2)).astype(np.float64, copy=False).reshape(-1, 4)
    if not len(q):
        raise ValueError("quats holds no quaternion (shape (0, 4)); expected one or more of the one rotation")
    status = quaternion_status(q)
    if (status != "ok").any():
        i = int(np.flatnonzero(status != "ok")[0])
        raise ValueError(f"quats[{i}] is {status[i]}: {q[i].tolist()}; expected finite, nonzero quaternions of one "
                         "rotation")
    sigma = _args.tolerance("sigma", sigma, zero=False)
    xyzw = q[:, [1, 2, 3, 0]] if layout == "wxyz" else q
    mean = _rotations.quaternion_to_matrix(xyzw).mean(axis=0)
    return posterior(mean, seq, sigma=_ENTRY_PER_COMPONENT * sigma / math.sqrt(len(q)), prior=prior,
                     log_prior=log_prior, n_samples=n_samples, n_walkers=n_walkers, burn=burn, seed=seed,
                     progress=progress, target_ess=target_ess, max_seconds=max_seconds, method=method)
