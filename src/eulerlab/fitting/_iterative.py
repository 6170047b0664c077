"""The iterative fits: optimistix solves, jit-compiled and vmapped over the batch (jax).

``fit(method="iterative")`` of three-axis sequences solves least squares on the tangent
parametrisation R = R0 exp(hat(w)): Gauss–Newton (Levenberg–Marquardt for the rows it does not
converge) with ``throw=False`` (a result code per row), then the rotation is decomposed into the
requested convention; it reproduces the closed-form projection to 1e-15 and shares its
uncertainties (:func:`~._closed_form.least_squares_result`). Sequences with fewer axes express only a
1- or 2-parameter family: they are fitted in angle space (:func:`fit_family`), and the residual says
how far the data are from the family. The robust fits (:mod:`._robust`) minimise their loss with
the "bfgs-newton" program here.

The programs run on blocks of :data:`SOLVER_BLOCK` rows and are kept on disk
(:mod:`._exported`), so a fresh process neither traces nor compiles them again.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import _backend, _rotations, ambiguity, so3
from .._extras import needs
from .._kernels import compose_entries
from ..conventions import Convention, convention
from ._closed_form import entry_sigma, least_squares_result
from ._exported import exported
from ._jacobian import body_jacobian
from ._losses import rho
from ._measured import FAR_FROM_ROTATION
from ._results import RESULT_NAMES, FitResult, result_names

__all__ = ["BFGS_TOL", "SOLVER_BLOCK", "fit_family", "fit_iterative", "solve_robust", "solve_tangent"]

#: what the jax paths are, in the message of a missing extra
ITERATIVE = "the iterative solvers (method='iterative', a robust loss, a one- or two-axis sequence)"

#: the iterative programs run on blocks of this many rows (the last padded with identity rows): one
#: program for every batch size, and a row's bits do not depend on the batch it came in (a dask chunk
#: and the whole array give the same answer; XLA's code for another batch shape may round differently)
SOLVER_BLOCK = 256

#: the BFGS stage of a robust fit stops here (Newton then converges to ``tol`` in a few steps)
BFGS_TOL = 1e-10

#: a solver program: (R0 or start angles (b, ...), M (b, 3, 3)[, scale (b,)]) -> (y (b, p), code (b,))
Program = Callable[..., Any]

_SOLVERS: dict[tuple[str, int, float, str | None, str], Program] = {}


def solve_tangent(r0: NDArray[np.float64], m: NDArray[np.float64], max_steps: int, tol: float,
                  seq: str | None = None) -> tuple[NDArray[np.float64], NDArray[np.int_]]:
    """Gauss–Newton on w (``seq`` None: R0 (n, 3, 3) the start, w (n, 3) the tangent step) or on the
    angles of ``seq`` (r0 then the start angles (n, k)) for every row of M (n, 3, 3) at once; on the
    tangent parametrisation J^T J = 2 I at the solution, so it converges quadratically (2 steps on
    average). Rows it does not bring to its tolerance are redone with Levenberg–Marquardt. Returns
    (w or the angles, the optimistix result code per row: an index of RESULT_NAMES)."""
    with needs("fit", ITERATIVE):
        import jax

    with jax.enable_x64(True):
        w, code = _run_solver("gauss-newton", max_steps, tol, seq, "l2", r0, m)
        if (code != 0).any():
            redo = np.flatnonzero(code != 0)
            w[redo], code[redo] = _run_solver("levenberg-marquardt", max_steps, tol, seq, "l2", r0[redo], m[redo])
        return w, code


def solve_robust(r0: NDArray[np.float64], m: NDArray[np.float64], scale: NDArray[np.float64], loss: str,
                 max_steps: int, tol: float) -> tuple[NDArray[np.float64], NDArray[np.int_]]:
    """min over w of c^2 sum rho((R0 exp(hat(w)) - M) / c) for every row at once (R0, M (n, 3, 3),
    the scale c (n,) in entry units; BFGS, then Newton on the gradient: see :mod:`._losses`).
    Returns (w (n, 3), the optimistix result code per row)."""
    with needs("fit", ITERATIVE):
        import jax

    with jax.enable_x64(True):
        return _run_solver("bfgs-newton", max_steps, tol, None, loss, r0, m, scale)


def _run_solver(method: str, max_steps: int, tol: float, seq: str | None, loss: str, r0: NDArray[np.float64],
                m: NDArray[np.float64],
                scale: NDArray[np.float64] | None = None) -> tuple[NDArray[np.float64], NDArray[np.int_]]:
    args = [r0, m] + ([] if scale is None else [scale])
    solve = exported(f"tangent-solver:{method}:{max_steps}:{tol!r}:{seq}:{loss}",
                     lambda: _tangent_solver(method, max_steps, tol, seq, loss), _shapes(*_blocks(args, 0)))
    w, code = _in_blocks(solve, args)
    return w, code


def _blocks(args: list[NDArray[np.float64]], start: int) -> list[NDArray[np.float64]]:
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


def _in_blocks(solve: Program, args: list[NDArray[np.float64]]) -> tuple[NDArray[Any], ...]:
    """``solve`` (a program of SOLVER_BLOCK rows, returning a tuple of outputs) over every block of
    ``args``: each output for the rows of ``args``, concatenated."""
    import jax.numpy as jnp

    n = len(args[0])
    outs = [solve(*map(jnp.asarray, _blocks(args, i))) for i in range(0, max(n, 1), SOLVER_BLOCK)]
    return tuple(np.concatenate([np.asarray(o[j]) for o in outs])[:n] for j in range(len(outs[0])))


def _shapes(*arrays: NDArray[np.float64]) -> list[Any]:
    """The jax argument specs of float64 numpy arrays (for :func:`._exported.exported`)."""
    import jax

    return [jax.ShapeDtypeStruct(a.shape, np.float64) for a in arrays]


def _tangent_solver(method: str, max_steps: int, tol: float, seq: str | None = None, loss: str = "l2") -> Program:
    """A jitted, vmapped optimistix solve (cached): least squares of R0 exp(hat(w)) ~ M over the
    tangent vector w (``seq=None``) or of compose(a, seq) ~ M over the angles a starting at y0
    (``method`` "gauss-newton" or "levenberg-marquardt"); or ("bfgs-newton") the robust ``loss``
    of the entries over each row's scale, over w."""
    key = (method, max_steps, tol, seq, loss)
    if key not in _SOLVERS:
        with needs("fit", ITERATIVE):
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


def fit_iterative(m: NDArray[np.float64], good: NDArray[np.bool_], status: NDArray[np.object_], conv: Convention,
                  sigma: ArrayLike | None, weights: ArrayLike | None, max_steps: int, tol: float) -> FitResult:
    """``fit(method="iterative")`` of three-axis sequences: the tangent solve from the
    decomposition of each measured matrix (its projection where decompose refuses it), then the
    uncertainties of :func:`~._closed_form.least_squares_result`."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        start = _rotations.decompose(m, conv, invalid="nan", tol=FAR_FROM_ROTATION)
    r0 = _rotations.compose(np.nan_to_num(start), conv).astype(np.float64, copy=False)
    no_start = ~np.isfinite(start).all(axis=1)  # rows decompose refused
    if no_start.any():
        r0[no_start] = so3.project(m[no_start])
    w, codes = solve_tangent(r0, m, max_steps, tol)
    rot = r0 @ so3.exp(w)
    angles = _rotations.decompose(rot, conv).astype(np.float64, copy=False)
    return least_squares_result(m, good, status, conv, rot, angles, codes, sigma, weights)


def fit_family(m: NDArray[np.float64], good: NDArray[np.bool_], status: NDArray[np.object_], conv: Convention,
               sigma: ArrayLike | None, weights: ArrayLike | None, max_steps: int, tol: float) -> FitResult:
    """One- and two-axis sequences: least squares in angle space over the family they express
    (measured (n, 3, 3) ``m``, rows not ``good`` replaced by the identity); the residual
    |M - R_hat| is the distance of the data from the family."""
    n, k = m.shape[0], conv.n_axes
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        start = np.nan_to_num(_rotations.decompose(m, conv, invalid="nan", tol=FAR_FROM_ROTATION)).astype(np.float64)
    angles, codes = solve_tangent(start, m, max_steps, tol, conv.seq)
    angles = ambiguity.wrap(angles)
    rot = _rotations.compose(angles, conv).astype(np.float64, copy=False)
    rss = np.where(good, np.sum((m - rot) ** 2, axis=(1, 2)), np.nan)  # rows not fitted (1e200 R too): NaN
    sig = entry_sigma(rss, 9 - k, sigma, weights)
    # J = d vec(R) / d a: |dR/da_j|_F^2 = 2 for a rotation about an axis; cross terms from the product
    b = body_jacobian(angles, conv)
    jtj = 2 * np.einsum("nik,nil->nkl", b, b)
    cov = sig[:, None, None] ** 2 * np.linalg.inv(jtj)
    stderr = np.sqrt(np.diagonal(cov, axis1=1, axis2=2))
    bad = ~good
    for arr in (angles, stderr, rot):
        arr[bad] = np.nan
    cov[bad] = np.nan
    residual = np.where(good, np.sqrt(rss), np.nan)
    return FitResult(seq=conv.seq, angles=angles, stderr=stderr, cov=cov, cov_tangent=np.full((n, 3, 3), np.nan),
                     sigma=sig, residual=residual, rotation=rot, converged=(codes == 0) & good, status=status,
                     lock_distance=np.full(n, np.nan), locked=np.zeros(n, dtype=bool), result=result_names(codes, good))
