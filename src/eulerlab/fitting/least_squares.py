"""Euler angles from noisy measured rotation matrices: least squares on SO(3).

Three-axis sequences (the default ``method="auto"``): the minimiser of sum |R - M|^2 over SO(3) is
the proper SVD projection (the MLE under i.i.d. Gaussian entry noise), computed in closed form,
batched in numpy (:mod:`._closed_form`: no jax, nothing to compile). ``method="iterative"`` (and
``bounds``) solve the same problem numerically: Gauss–Newton (Levenberg–Marquardt for the rows it
does not converge) on the tangent parametrisation R = R0 exp(hat(w)) with optimistix, jit-compiled
and vmapped over the batch with ``throw=False`` (a result code per item), then the rotation is
decomposed into the requested convention; it reproduces the projection to 1e-15. Both paths share
the uncertainties: the Fisher information (2 / sigma^2) I in the tangent space, mapped to the angles
through the body-frame Jacobian B of compose (cov_a = sigma^2 / 2 (B^T B)^-1, in closed form; at the
exact lock only a1 and a3 get infinite variances); near the lock the identifiable combination
``a1 + kappa a3`` keeps a finite standard error. Sequences with fewer axes express only a 1- or
2-parameter family: they are fitted in angle space (iteratively), and the residual says how far the
data are from the family.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np

from .. import _args, _backend, _dask, _rotations, ambiguity, so3
from .._kernels import compose_entries
from ..conventions import Convention, convention
from ._closed_form import (
    angle_covariance,
    body_jacobian,
    combination_stderr,
    information_covariances,
    information_eigen,
    proper_projection,
)
from ._exported import exported
from ._measured import FAR_FROM_ROTATION, measured_matrices, row_status
from ._robust import ENTRY_MAD, LOSSES, TUNING, loss_weights, rho

__all__ = ["METHODS", "FitResult", "concatenate", "fit"]

#: ``fit(method=...)``: "auto" (closed form where it is the same problem, else iterative),
#: "closed-form" (three axes, no bounds; else ValueError), "iterative" (optimistix everywhere)
METHODS = ("auto", "closed-form", "iterative")


@dataclass
class FitResult:
    """The fitted angles and their uncertainties, one entry per input matrix (batch shape B).

    Attributes:
        seq: the convention.
        angles: (B, k) radians, in the canonical box.
        stderr: (B, k) standard errors of the angles (radians; inf where not identifiable).
        cov: (B, k, k) covariance of the angles.
        cov_tangent: (B, 3, 3) covariance of the tangent vector w (R = R_hat exp(hat(w))).
        sigma: (B,) entry noise used: as given, or estimated from the residuals.
        residual: (B,) the root-sum-square misfit |M - R_hat|_F.
        rotation: (B, 3, 3) the fitted rotation R_hat.
        converged: (B,) the solver reached its tolerance (``result == "successful"``; always, for
            the rows the closed form fitted).
        status: (B,) "ok" or why the row was not fitted ("non-finite", "reflection", ...).
        lock_distance: (B,) radians from R_hat to the nearest locked rotation.
        locked: (B,) the data cannot tell R_hat from a locked rotation (distance < 3 sd).
        combination: (B,) the identifiable combination a1 + kappa * a3 (radians), three axes only.
        kappa: (B,) +1 (sum) or -1 (difference).
        combination_stderr: (B,) its standard error.
        result: (B,) the optimistix result name per row ("successful", "max_steps_reached", ...);
            "successful" for the rows the closed form fitted, "" for rows not fitted.
        loss_weights: the final weight the loss gave each number, times none of the user's
            ``weights`` (1 under "l2"; small for the outliers a robust loss discounts): (B, k), one
            per direction, for :func:`~eulerlab.fitting.fit_vectors`; (B, 3, 3), one per entry, for
            :func:`fit` with a robust loss; empty for :func:`fit` with ``loss="l2"``.
    """

    seq: str
    angles: np.ndarray
    stderr: np.ndarray
    cov: np.ndarray
    cov_tangent: np.ndarray
    sigma: np.ndarray
    residual: np.ndarray
    rotation: np.ndarray
    converged: np.ndarray
    status: np.ndarray
    lock_distance: np.ndarray
    locked: np.ndarray
    combination: np.ndarray = field(default_factory=lambda: np.empty(0))
    kappa: np.ndarray = field(default_factory=lambda: np.empty(0))
    combination_stderr: np.ndarray = field(default_factory=lambda: np.empty(0))
    result: np.ndarray = field(default_factory=lambda: np.empty(0))
    loss_weights: np.ndarray = field(default_factory=lambda: np.empty(0))

    def compute(self, **kwargs: Any) -> FitResult:
        """This result with every lazy (dask) field computed, in one ``dask.compute`` (keyword
        arguments go to it, e.g. ``scheduler=``); itself when nothing is lazy."""
        out: FitResult = _dask.compute_fields(self, **kwargs)
        return out

    def identifiable(self, i: int = 0, *, degrees: bool = False) -> str:
        """A one-line description of what the data fix for item ``i`` (in radians or degrees)."""
        if self.kappa.size == 0:
            return "all angles"
        name = "a1 + a3" if self.kappa.ravel()[i] > 0 else "a1 - a3"
        scale, unit = (180 / math.pi, "deg") if degrees else (1.0, "rad")
        value, err = self.combination.ravel()[i] * scale, self.combination_stderr.ravel()[i] * scale
        return f"{name} = {value:.6g} +- {err:.2g} {unit}"


def _solve_tangent(r0: np.ndarray, m: np.ndarray, max_steps: int, tol: float,
                   seq: str | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Gauss–Newton on w for every row at once (on this parametrisation J^T J = 2 I at the
    solution, so it converges quadratically: 2 steps on average); rows it does not bring to its
    tolerance are redone with Levenberg–Marquardt. Returns (w, optimistix result code per row)."""
    import jax

    with jax.enable_x64(True):
        w, code = _run_solver("gauss-newton", max_steps, tol, seq, "l2", r0, m)
        if (code != 0).any():
            redo = np.flatnonzero(code != 0)
            w[redo], code[redo] = _run_solver("levenberg-marquardt", max_steps, tol, seq, "l2", r0[redo], m[redo])
        return w, code


def _solve_robust(r0: np.ndarray, m: np.ndarray, scale: np.ndarray, loss: str, max_steps: int,
                  tol: float) -> tuple[np.ndarray, np.ndarray]:
    """min over w of c^2 sum rho((R0 exp(hat(w)) - M) / c) for every row at once (BFGS, then Newton
    on the gradient: see :mod:`._robust`). Returns (w, optimistix result code per row)."""
    import jax

    with jax.enable_x64(True):
        return _run_solver("bfgs-newton", max_steps, tol, None, loss, r0, m, scale)


def _run_solver(method: str, max_steps: int, tol: float, seq: str | None, loss: str, r0: np.ndarray,
                m: np.ndarray, scale: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    args = [r0, m] + ([] if scale is None else [scale])
    solve = exported(f"tangent-solver:{method}:{max_steps}:{tol!r}:{seq}:{loss}",
                     lambda: _tangent_solver(method, max_steps, tol, seq, loss), _shapes(*_blocks(args, 0)))
    w, code = _in_blocks(solve, args)
    return w, code


#: the iterative programs run on blocks of this many rows (the last padded with identity rows): one
#: program for every batch size, and a row's bits do not depend on the batch it came in (a dask chunk
#: and the whole array give the same answer; XLA's code for another batch shape may round differently)
SOLVER_BLOCK = 256


def _blocks(args: list[np.ndarray], start: int) -> list[np.ndarray]:
    """The block of SOLVER_BLOCK rows from ``start`` of each argument, padded with identity
    matrices, zero vectors or ones (a scale) past the end."""
    out = []
    for x in args:
        part = x[start:start + SOLVER_BLOCK]
        short = SOLVER_BLOCK - len(part)
        if short:
            fill = np.eye(3) if x.shape[1:] == (3, 3) else np.full(x.shape[1:], 1.0 if x.ndim == 1 else 0.0)
            part = np.concatenate([part, np.broadcast_to(fill, (short, *x.shape[1:]))])
        out.append(part)
    return out


def _in_blocks(solve: Any, args: list[np.ndarray]) -> Any:
    """``solve`` (a program of SOLVER_BLOCK rows) over every block of ``args``: its outputs for the
    rows of ``args``, concatenated (one output or a tuple of them)."""
    import jax.numpy as jnp

    n = len(args[0])
    outs = [solve(*map(jnp.asarray, _blocks(args, i))) for i in range(0, max(n, 1), SOLVER_BLOCK)]
    if isinstance(outs[0], tuple | list):
        return tuple(np.concatenate([np.asarray(o[j]) for o in outs])[:n] for j in range(len(outs[0])))
    return np.concatenate([np.asarray(o) for o in outs])[:n]


_SOLVERS: dict[tuple[str, int, float, str | None, str], Any] = {}

#: ``fit(loss=...)`` without sigma: the concurrent scale is frozen once no row's sigma estimate
#: changes by more than this (relative) between two solves
SCALE_RTOL = 1e-2

#: the smallest scale of a robust fit (entry units): measured matrices exact to rounding give an
#: estimated sigma of ~1e-16, below which the loss would no longer be smooth at any float step
SCALE_FLOOR = 1e-12

#: the BFGS stage of a robust fit stops here (Newton then converges to ``tol`` in a few steps)
BFGS_TOL = 1e-10

#: optimistix's result names (members of ``optimistix.RESULTS``); a fit's result code is the index
#: here (0: successful, also for the closed form), len(RESULT_NAMES) for a member not listed
RESULT_NAMES = ("successful", "max_steps_reached", "nonlinear_max_steps_reached", "nonlinear_divergence",
                "singular", "breakdown", "stagnation", "conlim", "nonfinite_input", "nonfinite")


def _tangent_solver(method: str, max_steps: int, tol: float, seq: str | None = None, loss: str = "l2") -> Any:
    """A jitted, vmapped optimistix solve (cached): least squares of R0 exp(hat(w)) ~ M over the
    tangent vector w (``seq=None``) or of compose(a, seq) ~ M over the angles a starting at y0
    (``method`` "gauss-newton" or "levenberg-marquardt"); or ("bfgs-newton") the robust ``loss``
    of the entries over each row's scale, over w."""
    key = (method, max_steps, tol, seq, loss)
    if key not in _SOLVERS:
        _backend.jax_compilation_cache()
        import jax
        import jax.numpy as jnp
        import optimistix as optx

        conv = convention(seq) if seq is not None else None

        def residual(y: Any, args: Any) -> Any:
            start, m = args[:2]
            if conv is None:
                return (start @ so3.exp(y) - m).ravel()
            ent = compose_entries(jnp, [y[i] for i in range(conv.n_axes)], conv)
            return (jnp.stack([jnp.stack(row) for row in ent]) - m).ravel()

        def cost(y: Any, args: Any) -> Any:
            c = args[2]
            return c * c * jnp.sum(rho(jnp, residual(y, args) / c, loss))

        def code_of(result: Any) -> Any:
            code = jnp.int32(len(RESULT_NAMES))  # by name, with optimistix's public RESULTS members
            for i, name in reversed(list(enumerate(RESULT_NAMES))):
                if hasattr(optx.RESULTS, name):
                    code = jnp.where(result == getattr(optx.RESULTS, name), i, code)
            return code

        def one(start: Any, m: Any, *scale: Any) -> Any:
            args = (start, m, *scale)
            y0 = jnp.zeros(3, dtype=m.dtype) if conv is None else start
            if method != "bfgs-newton":
                solver: Any = (optx.GaussNewton if method == "gauss-newton" else optx.LevenbergMarquardt)(
                    rtol=tol, atol=tol)
                sol: Any = optx.least_squares(residual, solver, y0, args=args, max_steps=max_steps, throw=False)
                return sol.value, code_of(sol.result)
            # Newton on the gradient from the start (often already in its basin: the robust start is within
            # the noise) and from where BFGS got to (its own, looser tolerance: it only has to reach the
            # basin); a converged Newton point is kept unless its cost is higher (by more than the rounding of
            # a cost that the outliers' nearly constant terms dominate: 3e-11 relative measured), else BFGS's
            near: Any = optx.minimise(cost, optx.BFGS(rtol=BFGS_TOL, atol=BFGS_TOL), y0, args=args,
                                      max_steps=4 * max_steps, throw=False)
            best, best_cost, code = near.value, cost(near.value, args), code_of(near.result)
            best_cost = jnp.where(jnp.isfinite(best_cost), best_cost, jnp.inf)  # a BFGS run that broke down
            for origin in (y0, near.value):
                polish: Any = optx.root_find(jax.grad(cost), optx.Newton(rtol=tol, atol=tol), origin, args=args,
                                             max_steps=max_steps, throw=False)
                after = cost(polish.value, args)
                keep = (polish.result == optx.RESULTS.successful) & jnp.isfinite(after) & (
                    (after <= best_cost + 1e-8 * jnp.abs(best_cost)) | ~jnp.isfinite(best_cost))
                best, best_cost = jnp.where(keep, polish.value, best), jnp.where(keep, after, best_cost)
                code = jnp.where(keep, 0, code)
            return best, code

        _SOLVERS[key] = jax.jit(jax.vmap(one))
    return _SOLVERS[key]


def _body_jacobian(angles: np.ndarray, conv: Convention) -> np.ndarray:
    """(n, 3, k): column j is vee(R^T dR/da_j), the body-frame rotation per unit angle rate."""
    import jax

    with jax.enable_x64(True):
        body = exported(f"body-jacobian:{conv.seq}", lambda: _body_jacobian_fn(conv), _shapes(*_blocks([angles], 0)))
        out: np.ndarray = _in_blocks(body, [angles])
        return out


def _shapes(*arrays: np.ndarray) -> list[Any]:
    """The jax argument specs of float64 numpy arrays (for :func:`._exported.exported`)."""
    import jax

    return [jax.ShapeDtypeStruct(a.shape, np.float64) for a in arrays]


_BODY: dict[str, Any] = {}


def _body_jacobian_fn(conv: Convention) -> Any:
    if conv.seq not in _BODY:
        _backend.jax_compilation_cache()
        import jax
        import jax.numpy as jnp

        def comp(a: Any) -> Any:
            ent = compose_entries(jnp, [a[i] for i in range(conv.n_axes)], conv)
            return jnp.stack([jnp.stack(row) for row in ent])

        def body(a: Any) -> Any:
            b = comp(a).T @ jnp.moveaxis(jax.jacfwd(comp)(a), -1, 0)  # (k, 3, 3): R^T dR/da_j
            return jnp.stack([b[:, 2, 1] - b[:, 1, 2], b[:, 0, 2] - b[:, 2, 0], b[:, 1, 0] - b[:, 0, 1]]) / 2

        _BODY[conv.seq] = jax.jit(jax.vmap(body))
    return _BODY[conv.seq]


def _combination(angles: np.ndarray, conv: Convention) -> tuple[np.ndarray, np.ndarray]:
    kappa = ambiguity.identifiable_sign(angles[:, 1], conv)
    return ambiguity.wrap(angles[:, 0] + kappa * angles[:, 2]), kappa


def concatenate(parts: list[FitResult]) -> FitResult:
    """One :class:`FitResult` of the rows of several batched ones (same convention), in order."""
    if not parts:
        raise ValueError("concatenate needs at least one FitResult")
    seqs = {p.seq for p in parts}
    if len(seqs) > 1:
        raise ValueError(f"cannot concatenate fits of different conventions: {sorted(seqs)}")
    values = {f.name: np.concatenate([getattr(p, f.name) for p in parts]) for f in fields(FitResult) if f.name != "seq"}
    return FitResult(seq=parts[0].seq, **values)


def fit(
    matrices: Any,
    seq: str | Convention,
    *,
    sigma: float | Any | None = None,
    weights: Any | None = None,
    bounds: Any | None = None,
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
        max_steps, tol: solver limits of the iterative path (steps, an integer >= 1, and the
            optimistix rtol = atol, a finite number > 0); checked always, used only there.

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
    """
    if _dask.is_dask(matrices):  # lazy, one fit per chunk (eulerlab._dask): the fields are dask arrays
        return _dask.lazy_fit(fit, {"matrices": (matrices, (3, 3))}, {"sigma": (sigma, 1), "weights": (weights, 1)},
                              {"seq": seq, "bounds": bounds, "method": method, "loss": loss, "scale": scale,
                               "max_steps": max_steps, "tol": tol})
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
        given = None if sigma is None else _sigma(np.zeros(len(m)), 6, sigma, weights)
        return _fit_robust(mg, good, status, conv, loss, scale, given, weights, max_steps, tol, single)
    if conv.n_axes < 3:
        return _fit_family(m, mg, good, status, conv, sigma, weights, max_steps, tol, single)
    if closed:
        rot = proper_projection(mg)
        angles = _rotations.decompose(rot, conv)
        codes = np.zeros(len(mg), dtype=int)
    elif bounds is None:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            start = _rotations.decompose(mg, conv, invalid="nan", tol=FAR_FROM_ROTATION)
        r0: np.ndarray = _rotations.compose(np.nan_to_num(start), conv)
        no_start = ~np.isfinite(start).all(axis=1)  # rows decompose refused
        if no_start.any():
            r0[no_start] = so3.project(mg[no_start])
        w, codes = _solve_tangent(r0, mg, max_steps, tol)
        rot = r0 @ so3.exp(w)
        angles = _rotations.decompose(rot, conv)
    else:
        from .search import search

        angles = np.array([search(mg[i], conv, bounds=bounds).angles for i in range(len(mg))])
        rot = _rotations.compose(angles, conv)
        codes = np.zeros(len(mg), dtype=int)
    rss = np.where(good, np.sum((mg - rot) ** 2, axis=(1, 2)), np.nan)  # rows not fitted (1e200 R too): NaN
    residual = np.sqrt(rss)
    sig = _sigma(rss, 6, sigma, weights)
    cov_t = (sig**2 / 2)[:, None, None] * np.eye(3)
    cov, stderr = angle_covariance(angles, conv, sig)
    dist = ambiguity.lock_distance_matrix(rot, conv)
    comb, kappa = _combination(angles, conv)
    comb_se = combination_stderr(angles, conv, sig)
    locked = dist < 3 * sig / math.sqrt(2)
    bad = ~good
    for arr in (angles, stderr, rot, comb, comb_se, dist):
        arr[bad] = np.nan
    cov[bad] = np.nan
    residual[bad] = np.nan
    res = FitResult(conv.seq, angles, stderr, cov, cov_t, sig, residual, rot, (codes == 0) & good, status,
                    dist, locked & good, comb, kappa, comb_se, _result_names(codes, good))
    return _squeeze(res) if single else res


def _fit_robust(mg: np.ndarray, good: np.ndarray, status: np.ndarray, conv: Convention, loss: str,
                scale: float | None, given: np.ndarray | None, weights: Any, max_steps: int, tol: float,
                single: bool, rounds: int = 5) -> FitResult:
    """``fit(loss="huber" | "cauchy")``: optimistix on the root residuals from the least-squares
    rotation; Huber first (convex: it converges from there), then Cauchy if asked. Without sigma or
    scale, sigma is re-estimated from the median |entry| of each new residual (M-estimation with
    concurrent scale) until it changes by less than ``SCALE_RTOL`` for every row (at most ``rounds``
    solves), then frozen for a last solve; ``converged`` is that solve's optimistix result. Every
    solve is of the whole batch (one compiled program per stage, not one per shrinking subset)."""
    n = len(mg)
    rot = _robust_start(mg)

    def sigma_now(r: np.ndarray) -> np.ndarray:
        return given if given is not None else np.median(np.abs(mg - r).reshape(n, 9), axis=1) / ENTRY_MAD

    def scale_of(sig: np.ndarray, stage: str) -> np.ndarray:
        c = np.full(n, scale) if scale is not None else TUNING[stage] * sig
        return np.maximum(c, SCALE_FLOOR)  # data exact to rounding: a scale of 0 would make the loss a step

    codes = np.zeros(n, dtype=int)
    sig = sigma_now(rot)
    for stage in ("huber",) if loss == "huber" else ("huber", loss):
        moving = good.copy()  # rows whose sigma estimate is still changing
        for _ in range(rounds if given is None and scale is None else 0):
            # only the rows still moving take the new rotation, so a row's path depends on its own data
            # alone, not on how long the rest of the batch (or a dask chunk) keeps iterating
            w, _code = _solve_robust(rot, mg, scale_of(sig, stage), stage, max_steps, tol)
            rot = np.where(moving[:, None, None], rot @ so3.exp(w), rot)
            with np.errstate(invalid="ignore", divide="ignore"):
                new = sigma_now(rot)
                still = moving & (np.abs(new - sig) > SCALE_RTOL * sig)
            sig = np.where(still, new, sig)  # a row that settled keeps the scale its rotation was solved at
            moving = still
            if not moving.any():
                break
        w, codes = _solve_robust(rot, mg, scale_of(sig, stage), stage, max_steps, tol)
        rot = rot @ so3.exp(w)
    c = scale_of(sig, loss)
    if weights is not None and given is None:
        sig = sig / np.sqrt(np.broadcast_to(np.asarray(weights, dtype=float), (n,)))
    lw = loss_weights(np.abs(mg - rot) / c[:, None, None], loss)
    # Fisher information with the final weights: J_k = R hat(e_k), info_kl = sum_ij W_ij J_k,ij J_l,ij
    jk = np.einsum("nij,kjl->knil", rot, so3.hat(np.eye(3)))
    info = np.einsum("nij,knij,lnij->nkl", lw, jk, jk)
    lam, axes, free = information_eigen(info, good)
    angles = _rotations.decompose(rot, conv)
    comb, kappa = _combination(angles, conv)
    cov, stderr, cov_t, comb_se = information_covariances(angles, conv, kappa, body_jacobian(angles, conv), lam,
                                                          axes, free, sig)
    rss = np.where(good, np.sum((mg - rot) ** 2, axis=(1, 2)), np.nan)
    dist = ambiguity.lock_distance_matrix(rot, conv)
    locked = good & (dist < 3 * stderr[:, 1])
    bad = ~good
    for arr in (angles, stderr, rot, comb, comb_se, dist, cov, cov_t, lw, sig):
        arr[bad] = np.nan
    res = FitResult(conv.seq, angles, stderr, cov, cov_t, sig, np.sqrt(rss), rot, (codes == 0) & good, status,
                    dist, locked, comb, kappa, comb_se, _result_names(codes, good), lw)
    return _squeeze(res) if single else res


def _robust_start(m: np.ndarray) -> np.ndarray:
    """(n, 3, 3): a start for a robust fit that no single bad entry drags: of the six rotations
    built from two columns (or two rows) of M and their cross product, projected, the one with the
    smallest sum of the 7 smallest squared entries of M - R (least trimmed squares). A bad entry
    corrupts one row and one column; some pair avoids both."""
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
    out: np.ndarray = cand[np.arange(len(m)), best]
    return out


def _sigma(rss: np.ndarray, dof: int, sigma: Any, weights: Any) -> np.ndarray:
    n = rss.shape[0]
    sig = np.sqrt(rss / dof) if sigma is None else np.broadcast_to(np.asarray(sigma, dtype=float), (n,)).astype(float)
    if weights is not None:
        sig = sig / np.sqrt(np.broadcast_to(np.asarray(weights, dtype=float), (n,)))
    return sig


def _fit_family(m: np.ndarray, mg: np.ndarray, good: np.ndarray, status: np.ndarray, conv: Convention,
                sigma: Any, weights: Any, max_steps: int, tol: float, single: bool) -> FitResult:
    """One- and two-axis sequences: least squares in angle space over the family they express;
    the residual |M - R_hat| is the distance of the data from the family."""
    n, k = m.shape[0], conv.n_axes
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        start = np.nan_to_num(_rotations.decompose(mg, conv, invalid="nan", tol=FAR_FROM_ROTATION))
    angles, codes = _solve_tangent(start, mg, max_steps, tol, conv.seq)
    angles = ambiguity.wrap(angles)
    rot = _rotations.compose(angles, conv)
    rss = np.where(good, np.sum((mg - rot) ** 2, axis=(1, 2)), np.nan)  # rows not fitted (1e200 R too): NaN
    sig = _sigma(rss, 9 - k, sigma, weights)
    # J = d vec(R) / d a: |dR/da_j|_F^2 = 2 for a rotation about an axis; cross terms from the product
    b = _body_jacobian(angles, conv)
    jtj = 2 * np.einsum("nik,nil->nkl", b, b)
    cov = sig[:, None, None] ** 2 * np.linalg.inv(jtj)
    stderr = np.sqrt(np.diagonal(cov, axis1=1, axis2=2))
    bad = ~good
    for arr in (angles, stderr, rot):
        arr[bad] = np.nan
    cov[bad] = np.nan
    residual = np.where(good, np.sqrt(rss), np.nan)
    nan = np.full(n, np.nan)
    empty = np.empty(0)
    res = FitResult(conv.seq, angles, stderr, cov, np.full((n, 3, 3), np.nan), sig, residual, rot,
                    (codes == 0) & good, status, nan, np.zeros(n, dtype=bool), empty, empty, empty,
                    _result_names(codes, good))
    return _squeeze(res) if single else res


def _result_names(codes: np.ndarray, good: np.ndarray) -> np.ndarray:
    """optimistix result names per row ("successful", "max_steps_reached", ...); "" where not fitted."""
    out = np.full(len(codes), "", dtype=object)
    for code in np.unique(codes[good]):
        out[good & (codes == code)] = RESULT_NAMES[code] if code < len(RESULT_NAMES) else "unknown"
    return out


def _squeeze(res: FitResult) -> FitResult:
    """A single matrix in gives unbatched fields out."""
    for name in ("angles", "stderr", "cov", "cov_tangent", "sigma", "residual", "rotation", "converged",
                 "status", "lock_distance", "locked", "combination", "kappa", "combination_stderr", "result",
                 "loss_weights"):
        value = getattr(res, name)
        if value.size:
            setattr(res, name, value[0])
    return res
