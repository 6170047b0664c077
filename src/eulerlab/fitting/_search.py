"""Bounded, constrained and global fits with nlopt.

* ``bounds``: per-angle (lo, hi) in radians, e.g. a gimbal's pitch within +-80 degrees. An outer
  angle is periodic: a box on it that spans a full turn is no constraint at all (it is dropped), and
  a narrower one is an arc that may straddle the +-pi seam; the search runs in a variable centred
  on the arc (a = centre + d, |d| <= half-width), so the bound never cuts a basin in two and never
  creates the spurious minima that a plain box on [-pi, pi] does.
* ``constraints``: functions g(a) <= 0 (radians), handled by COBYLA.
* local search: gradient-based SLSQP (analytic gradient through the body-frame Jacobian), with a
  derivative-free fallback (BOBYQA, or COBYLA under constraints) when it fails;
* :func:`global_search`: multi-start; returns every distinct minimum -- for an unconstrained
  three-axis fit both members of the non-uniqueness class, with the same misfit.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import _args, _rotations, ambiguity, so3
from .._extras import needs
from ..conventions import Convention, convention
from ._closed_form import least_squares_result
from ._jacobian import body_jacobian
from ._measured import one_rotation
from ._results import FitResult, Minimum, SearchResult

__all__ = ["fit_bounded", "global_search", "search"]

TWO_PI = 2 * math.pi


def _objective(m: np.ndarray, conv: Convention) -> Callable[[np.ndarray, np.ndarray], float]:
    """f(a) = |R(a) - M|_F^2 with its gradient 2 <R - M, R hat(b_j)> (b_j: body Jacobian)."""

    def f(a: np.ndarray, grad: np.ndarray) -> float:
        r = _rotations.compose(a, conv)
        d = r - m
        if grad.size:
            b = body_jacobian(a[None], conv)[0]
            for j in range(conv.n_axes):
                grad[j] = 2 * float(np.sum(d * (r @ so3.hat(b[:, j]))))
        return float(np.sum(d * d))

    return f


class _Box:
    """Per-angle bounds in a centred variable: a = centre + d (no bound: centre 0, d free)."""

    def __init__(self, conv: Convention, bounds: Sequence[tuple[float, float]] | None):
        k = conv.n_axes
        self.centre = np.zeros(k)
        self.lo = np.full(k, -np.inf)
        self.hi = np.full(k, np.inf)
        if bounds is None:
            return
        expected = f"{k} (lo, hi) pairs of finite numbers (radians) for {conv.seq!r}"
        if isinstance(bounds, str | bytes) or not hasattr(bounds, "__len__") or len(bounds) != k:
            raise ValueError(f"bounds must give {expected}, got {_args.show(bounds)}")
        periodic = [True] * k
        if k == 3:
            periodic[1] = False  # the middle angle lives on an interval, not a circle
        for i, pair in enumerate(bounds):
            if isinstance(pair, str | bytes) or not hasattr(pair, "__len__") or len(pair) != 2:
                raise ValueError(f"bounds[{i}] must be a (lo, hi) pair, got {_args.show(pair)}; expected {expected}")
            lo = _args.real_scalar(f"bounds[{i}][0]", pair[0])
            hi = _args.real_scalar(f"bounds[{i}][1]", pair[1])
            if not lo <= hi:
                raise ValueError(f"bounds[{i}] = ({lo!r}, {hi!r}): expected lo <= hi")
            if periodic[i] and hi - lo >= TWO_PI:
                continue  # a full turn: no constraint
            self.centre[i] = 0.5 * (lo + hi)
            self.lo[i], self.hi[i] = lo - self.centre[i], hi - self.centre[i]

    def to_var(self, a: np.ndarray) -> np.ndarray:
        d = np.asarray(a, dtype=float) - self.centre
        d = np.where(np.isfinite(self.lo), ambiguity.wrap(d), d)
        return np.clip(d, self.lo, self.hi)

    def to_angles(self, d: np.ndarray) -> np.ndarray:
        return ambiguity.wrap(self.centre + d)


def _local(f: Callable[[np.ndarray, np.ndarray], float], box: _Box, start: np.ndarray,
           constraints: Sequence[Callable[[np.ndarray], float]], tol: float) -> Minimum:
    with needs("fit", "bounded fits and searches (fit with bounds, search, global_search)"):
        import nlopt

    k = len(start)
    tried = []
    algorithms = [nlopt.LN_COBYLA] if constraints else [nlopt.LD_SLSQP, nlopt.LN_BOBYQA]
    for alg in algorithms:
        opt = nlopt.opt(alg, k)
        opt.set_min_objective(lambda d, g: f(box.to_angles(d), g))
        if np.isfinite(box.lo).any():
            opt.set_lower_bounds(np.where(np.isfinite(box.lo), box.lo, -1e3).tolist())
            opt.set_upper_bounds(np.where(np.isfinite(box.hi), box.hi, 1e3).tolist())
        for g in constraints:
            opt.add_inequality_constraint(lambda d, grad, g=g: float(g(box.to_angles(d))), 1e-12)
        opt.set_xtol_abs(tol)
        opt.set_ftol_abs(1e-20)
        opt.set_maxeval(2000)
        if alg == nlopt.LN_BOBYQA or alg == nlopt.LN_COBYLA:
            opt.set_initial_step(0.05)
        try:
            d = opt.optimize(box.to_var(start).tolist())
            code = opt.last_optimize_result()
        except (RuntimeError, ValueError, nlopt.RoundoffLimited) as exc:  # fall back to the next algorithm
            tried.append(f"{nlopt.algorithm_name(alg)}: {exc}")
            continue
        if code > 0:
            a = box.to_angles(np.asarray(d))
            return Minimum(angles=tuple(float(v) for v in a), misfit=float(opt.last_optimum_value()),
                           algorithm=nlopt.algorithm_name(alg), code=int(code))
        tried.append(f"{nlopt.algorithm_name(alg)}: result {code}")
    raise RuntimeError(f"nlopt found no minimum from {start.tolist()}: {'; '.join(tried)}")


def _arguments(matrix: ArrayLike, constraints: Sequence[Callable[[np.ndarray], float]], tol: float,
               what: str) -> tuple[np.ndarray, tuple[Callable[[np.ndarray], float], ...], float]:
    """The checked (matrix, constraints, tol) of :func:`search` / :func:`global_search`."""
    m = one_rotation(matrix, what)
    cons = _args.callables("constraints", constraints)
    return m, cons, _args.tolerance("tol", tol, zero=False)


def _starts(m: np.ndarray, conv: Convention, box: _Box) -> list[np.ndarray]:
    proj = so3.project(m)
    with warnings.catch_warnings():  # a start only: the family warning is not the caller's business here
        warnings.simplefilter("ignore")
        a = _rotations.decompose(proj, conv)
    starts = [a]
    if conv.n_axes == 3:
        starts.append(ambiguity.alternate(a, conv))
    starts.append(box.to_angles(np.zeros(conv.n_axes)))
    return starts


def search(matrix: ArrayLike, seq: str | Convention, *, bounds: Sequence[tuple[float, float]] | None = None,
           constraints: Sequence[Callable[[np.ndarray], float]] = (), tol: float = 1e-12) -> SearchResult:
    """The best fit of one matrix under bounds and constraints (local searches from the
    decomposition of its SVD projection, the other class member, and the box centre).

    Args:
        matrix: one (3, 3) measured rotation (finite, det > 0, max |M M^T - I| <= 0.25, as
            :func:`eulerlab.fitting.fit` requires).
        seq: the convention.
        bounds: one finite (lo, hi) pair per angle, radians (None: unbounded).
        constraints: functions g(angles) that must stay <= 0.
        tol: nlopt's xtol, a finite number > 0.

    Returns:
        A :class:`~eulerlab.fitting.SearchResult`: the best angles, their misfit, the algorithm,
        and every distinct minimum found (``members``).

    Raises:
        ValueError: naming the bad argument (any of the above).
        MissingLibrary: nlopt is not installed (the ``fit`` extra).

    Examples:
        >>> import numpy as np, eulerlab
        >>> from eulerlab.fitting import search
        >>> m = eulerlab.compose([0.2, 1.5, -0.3], "ZYX")          # pitch 1.5 rad
        >>> res = search(m, "ZYX", bounds=[(-3.15, 3.15), (-1.4, 1.4), (-3.15, 3.15)])   # a gimbal stops at 1.4
        >>> res.angles.round(6).tolist()
        [0.2, 1.4, -0.3]
    """
    conv = convention(seq)
    m, constraints, tol = _arguments(matrix, constraints, tol, "search")
    box = _Box(conv, bounds)
    f = _objective(m, conv)
    found = [_local(f, box, s, constraints, tol) for s in _starts(m, conv, box)]
    members = _distinct(found, conv)
    best = members[0]
    return SearchResult(seq=conv.seq, angles=np.array(best.angles), misfit=best.misfit, algorithm=best.algorithm,
                        members=members)


def global_search(matrix: ArrayLike, seq: str | Convention, *, n_starts: int = 32, seed: int = 0,
                  bounds: Sequence[tuple[float, float]] | None = None,
                  constraints: Sequence[Callable[[np.ndarray], float]] = (), tol: float = 1e-12) -> SearchResult:
    """Multi-start search: every distinct local minimum with its misfit, best first. Without bounds
    a three-axis fit has two global minima, the two members of the non-uniqueness class.

    Args:
        matrix: one (3, 3) measured rotation, as for :func:`search`.
        seq: the convention.
        n_starts: random starts besides the deterministic ones of :func:`search`, an integer >= 1.
        seed: the random starts' seed, an integer >= 0.
        bounds: as for :func:`search`.
        constraints: as for :func:`search`.
        tol: as for :func:`search`.

    Returns:
        A :class:`~eulerlab.fitting.SearchResult` whose ``members`` are every distinct local
        minimum, best first.

    Raises:
        ValueError: naming the bad argument.
        MissingLibrary: nlopt is not installed (the ``fit`` extra).

    Examples:
        >>> import eulerlab
        >>> from eulerlab.fitting import global_search
        >>> res = global_search(eulerlab.compose([0.3, 1.0, -0.2], "ZYX"), "ZYX")
        >>> [[round(a, 6) for a in m.angles] for m in res.members]   # both members of the class, the same misfit
        [[0.3, 1.0, -0.2], [-2.841593, 2.141593, 2.941593]]
    """
    conv = convention(seq)
    m, constraints, tol = _arguments(matrix, constraints, tol, "global_search")
    n_starts = _args.count("n_starts", n_starts)
    seed = _args.seed("seed", seed)
    box = _Box(conv, bounds)
    f = _objective(m, conv)
    rng = np.random.default_rng(seed)
    starts = _starts(m, conv, box) + [rng.uniform(-math.pi, math.pi, conv.n_axes) for _ in range(n_starts)]
    found = []
    for s in starts:
        try:
            found.append(_local(f, box, s, constraints, tol))
        except RuntimeError:
            continue
    members = _distinct(found, conv)
    if not members:
        raise RuntimeError("no start converged")
    best = members[0]
    return SearchResult(seq=conv.seq, angles=np.array(best.angles), misfit=best.misfit, algorithm=best.algorithm,
                        members=members)


def _distinct(found: list[Minimum], conv: Convention, tol: float = 1e-6) -> list[Minimum]:
    """Distinct minima, best first; among equally good ones the triple in the canonical box first."""
    def key(x: Minimum) -> tuple[float, bool]:
        a = np.array(x.angles)
        canonical = np.allclose(ambiguity.canonicalize(a, conv), a, atol=1e-9)
        return (round(x.misfit, 12), not canonical)

    def signature(x: Minimum) -> np.ndarray:
        """The triple itself; at a lock, what the rotation fixes (middle angle and a1 + kappa a3), so
        that the whole one-parameter family counts as one minimum."""
        a = np.array(x.angles)
        if conv.n_axes == 3 and ambiguity.lock_distance(a, conv) < 1e-6:
            kappa = float(ambiguity.identifiable_sign(a[1], conv))
            return np.array([a[1], a[0] + kappa * a[2], 0.0])
        return a

    out: list[Minimum] = []
    for x in sorted(found, key=key):
        sx = signature(x)
        if all(np.max(np.abs(ambiguity.wrap(sx - signature(y)))) > tol for y in out):
            out.append(x)
    return out


def fit_bounded(m: NDArray[np.float64], good: NDArray[np.bool_], status: NDArray[np.object_], conv: Convention,
                bounds: Sequence[tuple[float, float]], sigma: ArrayLike | None,
                weights: ArrayLike | None) -> FitResult:
    """``fit(bounds=...)`` of three-axis sequences: :func:`search` of each measured matrix of the
    (n, 3, 3) ``m`` (rows not ``good`` replaced by the identity), with the uncertainties of the
    unconstrained curvature at the bounded solution (:func:`~._closed_form.least_squares_result`)."""
    angles = np.array([search(m[i], conv, bounds=bounds).angles for i in range(len(m))], dtype=np.float64)
    rot = _rotations.compose(angles, conv).astype(np.float64, copy=False)
    return least_squares_result(m, good, status, conv, rot, angles, np.zeros(len(m), dtype=int), sigma, weights)
