"""Posteriors of Euler angles near (and away from) gimbal lock, sampled with emcee.

Under i.i.d. Gaussian entry noise sigma and the Haar prior, the posterior of the rotation is
matrix-Fisher(M / sigma^2): p(R | M) ~ exp(tr(M^T R) / sigma^2). Sampling it in Euler coordinates
near the lock is a trap (a narrow, curved ridge along the free combination that wraps at +-pi), so
the ensemble sampler runs in the tangent space at the MLE, R = R_hat exp(hat(w)), |w| < pi, where
the posterior is a smooth, nearly Gaussian blob; the Haar measure there has density
J(w) = 4 sin^2(|w|/2) / |w|^2. Each sample is then mapped to angles, as the class member nearest
the MLE's angles (so the samples do not split across +-pi). A prior over angles (a density in
radians^-3) replaces the Haar prior through the factor prior(a) / haar_density(a).
"""

from __future__ import annotations

import math
import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, TypedDict, Unpack

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import _args, _rotations, ambiguity, so3
from .._extras import needs
from ..conventions import Convention, convention
from ._matrix_fisher import sample_matrix_fisher
from ._measured import one_rotation
from ._results import PosteriorResult
from ._vectors import attitude_profile

__all__ = ["METHODS", "autocorrelation_time", "posterior", "posterior_vectors"]

#: the sampler, in the message of a missing extra
EMCEE = "posterior sampling with method='emcee' (method='exact' needs no extra)"

#: ``posterior(method=...)``: emcee in the tangent space (any prior), or exact i.i.d. draws (Haar prior)
METHODS = ("emcee", "exact")
#: the entry noise a posterior is sampled for, by method. Above 1e12 the posterior is the prior (the
#: entries of a rotation lie in [-1, 1]). Below, float64 cannot follow it: emcee compares log densities
#: tr(M^T R) / sigma^2 whose rounding (1e-16 / sigma^2) reaches 1 near sigma = 1e-8 (measured: the
#: acceptance falls from 0.65 at 1e-7 to 0.2 at 1e-8 and 0.03 at 1e-9, widths off by 40%); the exact
#: sampler works in the eigenbasis of M / sigma^2 and keeps its widths to 1e-12 (measured)
SIGMA_RANGE = {"emcee": (1e-7, 1e12), "exact": (1e-12, 1e12)}
#: the most samples (walkers x kept steps, or i.i.d. draws) held in memory: 2**23 x 3 angles of
#: float64, with emcee's own chain and log-probabilities beside them, is about 0.5 GB
MAX_SAMPLES = 2**23


def _log_haar_jacobian(theta: np.ndarray) -> np.ndarray:
    """log(4 sin^2(t/2) / t^2), stable at t = 0 (where it is 0)."""
    half = 0.5 * theta
    small = half < 1e-4
    ratio = np.where(small, 1 - half**2 / 6, np.sin(half) / np.where(small, 1.0, half))
    with np.errstate(divide="ignore", invalid="ignore"):  # |w| >= 2 pi (wide walkers): masked by the caller
        return 2 * np.log(ratio)


def _agreement(w: NDArray[np.float64], c: NDArray[np.float64]) -> NDArray[np.float64]:
    """tr(C^T exp(hat w)) for each row of ``w`` (n, 3) and one 3x3 ``c``, without forming a matrix.

    With C = R_hat^T M the posterior's log-likelihood is tr(M^T R_hat exp(hat w)) / sigma^2 =
    tr(C^T exp(hat w)) / sigma^2, and emcee asks for it twice a step: building a 3x3 matrix per walker
    was most of its time. Rodrigues' exp(K) = I + A K + B K^2 (K = hat w, t = |w|, A = sin t / t,
    B = 2 sin^2(t/2) / t^2) with K^2 = w w^T - t^2 I gives
    tr C + A tr(C^T K) + B (w^T C w - t^2 tr C), where tr(C^T K) = w . vee(C - C^T).
    """
    t2 = np.sum(w * w, axis=1)
    theta = np.sqrt(t2)
    small = theta < 1e-4  # A and B by their series to t^2 there: the t^4 terms are under 1e-17
    safe = np.where(small, 1.0, theta)
    half = np.sin(0.5 * safe) / safe
    a_coef = np.where(small, 1 - t2 / 6, np.sin(safe) / safe)
    b_coef = np.where(small, 0.5 - t2 / 24, 2 * half * half)
    trace = np.trace(c)
    v = np.array([c[2, 1] - c[1, 2], c[0, 2] - c[2, 0], c[1, 0] - c[0, 1]])
    quad = np.einsum("ni,ij,nj->n", w, c, w)
    out: NDArray[np.float64] = trace + a_coef * (w @ v) + b_coef * (quad - t2 * trace)
    return out


def autocorrelation_time(chain: np.ndarray) -> float:
    """Integrated autocorrelation time of an (steps, walkers) chain (emcee's estimator; its
    "chain too short" warning is not raised: the ESS reported says how long the chain was).
    NaN where it is undefined (a walker that never moved in a very short chain)."""
    import logging

    with needs("fit", EMCEE):
        import emcee

    log = logging.getLogger("emcee.autocorr")
    level = log.level
    log.setLevel(logging.ERROR)
    try:
        with np.errstate(invalid="ignore", divide="ignore"):
            return float(emcee.autocorr.integrated_time(chain[:, :, None], quiet=True)[0])
    finally:
        log.setLevel(level)


class SamplerOptions(TypedDict, total=False):
    """The keyword options of :func:`posterior` that :func:`posterior_vectors` passes on (same meanings)."""

    prior: str | Callable[[np.ndarray], np.ndarray]
    log_prior: Callable[[np.ndarray], np.ndarray] | None
    n_samples: int
    n_walkers: int
    burn: int
    seed: int | None
    progress: Callable[[int, int], None] | None
    target_ess: float
    max_seconds: float
    method: str


def posterior(
    matrix: ArrayLike,
    seq: str | Convention,
    *,
    sigma: float,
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
    """Sample the posterior of the angles of one measured matrix.

    Args:
        matrix: (3, 3) measured matrix: finite, det > 0, max |M M^T - I| <= 0.25 (the rows
            :func:`eulerlab.fitting.fit` fits; others raise a ValueError saying which check failed).
        seq: a three-axis sequence.
        sigma: entry noise, a number in :data:`SIGMA_RANGE` ([1e-7, 1e12] for emcee, [1e-12, 1e12]
            exact).
        prior: ``"haar"`` (uniform on SO(3)), or a function of (n, 3) angles (radians) returning
            their prior density per radian^3 (it need not be normalised).
        log_prior: instead of ``prior``, the log of that density (use it for sharp priors, whose
            density underflows to 0 a few widths away).
        n_samples: the least samples kept (after ``burn`` steps per walker), an integer in
            [1, :data:`MAX_SAMPLES`] (rounded up to a whole number of steps of all walkers); more are
            drawn, in rounds, until ``target_ess`` is met.
        n_walkers: emcee walkers, an integer >= 6 (twice the dimension, as emcee's moves need).
        burn: steps per walker discarded, an integer >= 0.
        seed: None or an integer >= 0, for reproducibility.
        progress: called as ``progress(steps_done, steps_planned)`` every few emcee steps (the plan
            grows when a round shows that more are needed).
        target_ess: the effective sample size every angle and the identifiable combination must
            reach (a number in [0, :data:`MAX_SAMPLES`]), together with a chain longer than 50 of their
            integrated autocorrelation times (emcee's reliability rule for the estimate); the rounds
            also stop (``converged=False``, a RuntimeWarning) where the chain would hold more than
            :data:`MAX_SAMPLES` samples. 0: stop after
            ``n_samples``, whatever the chain looks like (``converged`` then says whether it is
            50 autocorrelation times long).
        max_seconds: wall-time limit of the rounds (a number > 0, ``inf`` for none; the burn-in and one kept step
            always run); when it runs out first, the samples so far are returned with
            ``converged=False`` and a RuntimeWarning.
        method: ``"emcee"`` (default; any prior) or ``"exact"``: ``n_samples`` i.i.d. draws of the
            Haar-prior posterior (matrix-Fisher) by rejection from an angular central Gaussian
            (:mod:`eulerlab.fitting.matrix_fisher`): ESS = n_samples, tau = 1, no walkers, no burn-in.

    Returns:
        A :class:`~eulerlab.fitting.PosteriorResult`: the samples (n, 3), the MLE, ESS, acceptance,
        ``converged``; ``summary()`` and ``to_arviz()``.

    Raises:
        ValueError: naming the bad argument (any of the above).
        MissingLibrary: ``method="emcee"`` without emcee installed (the ``fit`` extra).

    Examples:
        >>> import eulerlab
        >>> from eulerlab.fitting import posterior
        >>> m = eulerlab.compose([0.4, 1.5678, -0.7], "ZYX")               # 0.003 rad from the lock
        >>> post = posterior(m, "ZYX", sigma=0.01, method="exact", n_samples=4000, seed=0)   # no extra needed
        >>> post.samples.shape, post.summary()["identifiable"]["combination"]
        ((4000, 3), 'a1 - a3')
    """
    conv = _three_axis(seq, "posterior")
    m = matrix.matrix if isinstance(matrix, _Profile) else one_rotation(matrix, "posterior")
    sigma = _args.tolerance("sigma", sigma, zero=False)
    method = _args.choice("method", method, METHODS)
    lo, hi = SIGMA_RANGE[method]
    if not lo <= sigma <= hi:
        hint = "; method='exact' samples down to 1e-12" if method == "emcee" and sigma < lo else ""
        raise ValueError(f"sigma must be a number in [{lo:g}, {hi:g}] for method={method!r} (the entry noise of a "
                         f"rotation matrix, whose entries lie in [-1, 1]: below, float64 cannot follow the "
                         f"posterior; above, it is the prior){hint}, got {sigma!r}")
    n_samples = _args.count("n_samples", n_samples)
    if n_samples > MAX_SAMPLES:
        raise ValueError(f"n_samples must be <= {MAX_SAMPLES} (the samples are kept in memory, about 0.5 GB at "
                         f"that count), got {n_samples!r}")
    n_walkers = _args.count("n_walkers", n_walkers, minimum=6)
    burn = _args.count("burn", burn, minimum=0)
    seed = _args.seed("seed", seed)
    target_ess = _args.tolerance("target_ess", target_ess)
    if target_ess > MAX_SAMPLES:
        raise ValueError(f"target_ess must be a number in [0, {MAX_SAMPLES}] (an effective sample size cannot exceed "
                         f"the samples, which are kept in memory), got {target_ess!r}")
    max_seconds = _args.tolerance("max_seconds", max_seconds, zero=False, inf=True)
    if n_walkers * max(burn, 1) > MAX_SAMPLES:
        raise ValueError(f"n_walkers x burn must be <= {MAX_SAMPLES} (emcee keeps every step in memory), got "
                         f"{n_walkers} x {burn}")
    for name, fn in (("log_prior", log_prior), ("progress", progress)):
        if fn is not None and not callable(fn):
            raise ValueError(f"{name} must be a function or None, got {_args.show(fn)}")
    if not (isinstance(prior, str) and prior == "haar") and not callable(prior):
        raise ValueError(f"prior must be 'haar' or a callable density over angles, got {prior!r}")
    if log_prior is not None and callable(prior):
        raise ValueError("give prior= or log_prior=, not both")
    if log_prior is None and callable(prior):
        density = prior

        def log_prior(a: np.ndarray) -> np.ndarray:
            with np.errstate(divide="ignore"):
                out: np.ndarray = np.log(np.asarray(density(a), dtype=float))
                return out
    if method == "exact" and (log_prior is not None or callable(prior)):
        raise ValueError("method='exact' samples the Haar-prior posterior only; use method='emcee' with a prior")
    r_hat = so3.project(m)
    mle = _rotations.decompose(r_hat, conv).astype(np.float64, copy=False)
    if method == "exact":
        return _exact(m, sigma, conv, mle, n_samples, np.random.default_rng(seed))

    precision = (1.0 / sigma) ** 2  # not 1 / sigma**2: sigma**2 overflows a float long before 1 / sigma does
    c = np.asarray(r_hat.T @ m, dtype=np.float64)

    def log_prob(w: np.ndarray) -> np.ndarray:
        theta = np.sqrt(np.sum(w * w, axis=1))
        lp = _agreement(w, c) * precision + _log_haar_jacobian(theta)
        if log_prior is not None:
            r = r_hat @ so3.exp(w)
            a = _rotations.decompose(r, conv)
            with np.errstate(divide="ignore"):
                lp = lp + np.asarray(log_prior(a), dtype=float) - np.log(so3.haar_density(a, conv))
        return np.where(theta < math.pi, lp, -np.inf)

    rng = np.random.default_rng(seed)
    # the walkers start about one posterior width from the MLE (sigma / sqrt 2 per tangent axis), inside
    # the ball |w| < pi where the map is one to one
    spread = min(sigma / math.sqrt(2), 0.5)
    start = rng.normal(0.0, spread, (n_walkers, 3))
    finite = np.isfinite(log_prob(start))
    if not finite.any():
        raise ValueError("the posterior is zero around the maximum-likelihood rotation: the prior excludes "
                         "what the data say (or sigma is far too small)")
    if not finite.all():  # walkers must start where the density is positive: copy good ones, jittered
        good = start[finite]
        pick = good[rng.integers(0, len(good), int((~finite).sum()))]
        start[~finite] = pick + rng.normal(0.0, 1e-3 * spread, pick.shape)
    with needs("fit", EMCEE):
        import emcee
    sampler = emcee.EnsembleSampler(n_walkers, 3, log_prob, vectorize=True)
    sampler.random_state = np.random.RandomState(int(rng.integers(2**31))).get_state()
    t0 = time.perf_counter()
    planned = burn + -(-n_samples // n_walkers)
    done, state = 0, start
    most_steps = burn + MAX_SAMPLES // n_walkers  # the chain in memory stays within MAX_SAMPLES samples
    planned = min(planned, most_steps)
    while True:
        for stepped in sampler.sample(state, iterations=planned - done):
            state = stepped  # where the next round starts
            done += 1
            if progress is not None and (done % 25 == 0 or done == planned):
                progress(done, planned)
            if done > burn and time.perf_counter() - t0 > max_seconds:  # burn-in and one kept step first
                break
        draws = _draws(sampler, burn, r_hat, conv, mle)
        need = _steps_needed(draws, target_ess, n_walkers)
        out_of_time = time.perf_counter() - t0 > max_seconds
        full = done >= most_steps
        if need <= draws.steps or out_of_time or full or target_ess == 0:
            break
        # a little more than the estimate (tau grows with the chain), within the memory bound
        planned = min(burn + math.ceil(1.2 * need), most_steps)
    seconds = time.perf_counter() - t0
    converged = need <= draws.steps
    if not converged and target_ess > 0:  # target_ess=0 asked for n_samples and no more: no warning
        known = math.isfinite(draws.min_ess) and math.isfinite(draws.max_tau)
        where = (f"the ESS is {draws.min_ess:.0f} (target {target_ess:g}) and the chain is "
                 f"{draws.steps / max(draws.max_tau, 1e-300):.0f} autocorrelation times long (want 50)" if known
                 else f"the ESS cannot be estimated yet (target {target_ess:g})")
        if full:
            why, fix = f"the chain reached MAX_SAMPLES={MAX_SAMPLES} samples", "lower target_ess"
        else:
            why, fix = f"max_seconds={max_seconds:g} ran out", "raise max_seconds, or lower target_ess"
        warnings.warn(f"posterior: {why} after {draws.steps} steps of {n_walkers} walkers after burn-in; {where}: "
                      f"{fix}", RuntimeWarning, stacklevel=2)
    return PosteriorResult(seq=conv.seq, samples=draws.angles, mle=mle, tau=draws.tau, ess=draws.ess,
                           acceptance=float(np.mean(sampler.acceptance_fraction)), kappa=draws.kappa,
                           combination=draws.combination, combination_tau=draws.combination_tau,
                           combination_ess=draws.combination_ess, n_walkers=n_walkers, converged=converged,
                           seconds=seconds)


def posterior_vectors(
    body: ArrayLike,
    reference: ArrayLike,
    seq: str | Convention,
    *,
    sigma: float,
    weights: ArrayLike | None = None,
    **options: Unpack[SamplerOptions],
) -> PosteriorResult:
    """The posterior of the angles from one set of vector observations (as
    :func:`~eulerlab.fitting.fit_vectors` takes them: body (k, 3) in the sensor frame, reference
    (k, 3) in the world frame, reference ~ R @ body), for isotropic direction noise ``sigma`` per
    component (radians) and relative ``weights`` (k,).

    The likelihood exp(-sum_i w_i |r_i - R b_i|^2 / (2 sigma^2)) is matrix-Fisher again, with the
    attitude profile matrix B = sum_i w_i r_i b_i^T in the place of the measured matrix, so every
    option of :func:`posterior` applies (``options``: prior, log_prior, n_samples, n_walkers, burn,
    seed, progress, target_ess, max_seconds, method).

    Args:
        body: (k, 3) directions in the sensor frame.
        reference: (k, 3) the same directions in the world frame.
        seq: a three-axis convention.
        sigma: the direction noise per component, radians.
        weights: (k,) relative weights (None: equal).
        **options: as for :func:`posterior`.

    Returns:
        A :class:`~eulerlab.fitting.PosteriorResult`, as :func:`posterior` gives it.

    Raises:
        ValueError: as :func:`~eulerlab.fitting.fit_vectors` for the vectors (shapes, NaN, zero-length
            vectors, weights), as :func:`posterior` for the rest; also when the directions do not fix
            the attitude (all parallel), where the posterior is improper along the free axis.

    Examples:
        >>> import numpy as np, eulerlab
        >>> from eulerlab.fitting import posterior_vectors
        >>> reference = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])
        >>> body = reference @ eulerlab.compose([0.3, 0.2, -0.1], "ZYX")
        >>> post = posterior_vectors(body, reference, "ZYX", sigma=0.003, method="exact", n_samples=2000, seed=0)
        >>> post.samples.shape
        (2000, 3)
    """
    _three_axis(seq, "posterior_vectors")
    return posterior(_Profile(attitude_profile(body, reference, weights)), seq, sigma=sigma, **options)


@dataclass(frozen=True)
class _Profile:
    """An attitude profile matrix standing in for the measured matrix (posterior_vectors): taken
    as it is, not screened as a measured rotation."""

    matrix: NDArray[np.float64]

    def __array__(self) -> NDArray[np.float64]:
        return self.matrix


def _three_axis(seq: str | Convention, what: str) -> Convention:
    conv = convention(seq)
    if conv.n_axes != 3:
        raise ValueError(f"{what} needs a three-axis sequence (e.g. 'ZYX', 'ZXZ'), got {conv.seq!r}")
    return conv


def _exact(m: np.ndarray, sigma: float, conv: Convention, mle: np.ndarray, n: int,
           rng: np.random.Generator) -> PosteriorResult:
    """``n`` i.i.d. draws of the matrix-Fisher(M / sigma^2) posterior, as angles near the MLE's."""
    t0 = time.perf_counter()
    rot, accept = sample_matrix_fisher(m * (1.0 / sigma) ** 2, n, rng)
    angles = ambiguity.nearest(_rotations.decompose(rot, conv), conv, np.broadcast_to(mle, (n, 3)))
    kappa = int(ambiguity.identifiable_sign(mle[1], conv))
    return PosteriorResult(seq=conv.seq, samples=angles, mle=mle, tau=np.ones(3), ess=np.full(3, float(n)),
                           acceptance=accept, kappa=kappa, combination=angles[:, 0] + kappa * angles[:, 2],
                           combination_tau=1.0, combination_ess=float(n), n_walkers=1, converged=True,
                           seconds=time.perf_counter() - t0)


@dataclass(kw_only=True)
class _Draws:
    """The chain after burn-in, as angles, with its autocorrelation diagnostics."""

    angles: np.ndarray
    steps: int
    tau: np.ndarray
    ess: np.ndarray
    kappa: int
    combination: np.ndarray
    combination_tau: float
    combination_ess: float

    @property
    def min_ess(self) -> float:
        return float(min(np.min(self.ess), self.combination_ess))

    @property
    def max_tau(self) -> float:
        return float(max(np.max(self.tau), self.combination_tau))


def _draws(sampler: Any, burn: int, r_hat: np.ndarray, conv: Convention, mle: np.ndarray) -> _Draws:
    w = sampler.get_chain(discard=burn)  # (steps, walkers, 3)
    angles = _rotations.decompose(r_hat @ so3.exp(w.reshape(-1, 3)), conv)
    angles = ambiguity.nearest(angles, conv, np.broadcast_to(mle, angles.shape))
    chain = angles.reshape(w.shape)
    tau = np.array([autocorrelation_time(chain[:, :, k]) for k in range(3)])
    kappa = int(ambiguity.identifiable_sign(mle[1], conv))
    comb = angles[:, 0] + kappa * angles[:, 2]
    ctau = autocorrelation_time(comb.reshape(w.shape[:2]))
    n = angles.shape[0]
    with np.errstate(divide="ignore", invalid="ignore"):  # tau NaN or 0 in chains too short to tell
        ess, cess = n / tau, n / ctau if ctau else math.inf
    return _Draws(angles=angles, steps=w.shape[0], tau=tau, ess=ess, kappa=kappa, combination=comb,
                  combination_tau=ctau, combination_ess=cess)


def _steps_needed(draws: _Draws, target_ess: float, n_walkers: int) -> int:
    """Steps (after burn-in) the chain needs for ``target_ess`` in every angle and the combination
    and a length of 50 autocorrelation times, from the current estimates (while tau is undefined,
    twice the current length)."""
    taus = np.append(draws.tau, draws.combination_tau)
    if not np.isfinite(taus).all():
        return draws.steps * 2
    tau = float(np.max(taus))
    return max(math.ceil(target_ess * tau / n_walkers), math.ceil(50 * tau))
