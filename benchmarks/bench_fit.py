"""1e4 three-axis fits, side by side (``make bench-fit``): eulerlab.fitting.fit in closed form (the
default, numpy) and iterative (optimistix, vmapped), against a ``scipy.optimize.least_squares`` loop on
the same tangent residual and start and against the bare SVD projection + decompose; plus the
first-call costs in fresh processes (``python -c``, timed after ``import eulerlab``) and the wall time
of ``eulerlab fit`` on a 1,000-row CSV including the interpreter start. Every measurement is repeated
(``--repeat``, default 3) and printed as min .. max, with the ratios of the medians.

Robust fits (``loss="huber" | "cauchy"``, issue 14) of 2,000 matrices with a glitched entry each are timed
against a ``scipy.optimize.least_squares(loss=...)`` loop with the same fixed scale (sigma given).

``fit_series`` of a trajectory through the lock is timed against ``fit`` of the same matrices and against
its continuity pass written sample by sample (``ambiguity.nearest`` per sample, as fit_series did until
2026-12-25).

Targets (issue 13): first closed-form fit of 1e4 < 0.3 s; steady scipy loop / fit >= 100x; fit / SVD
<= 2x; ``eulerlab fit`` 1,000 rows < 2.5 s; first iterative fit with a warm jax cache < 1 s.

``--docs`` adds the run to the "fit" section of ``docs/tutorials/fit-matrices.md`` (:mod:`_docs`).
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time
import warnings
from collections.abc import Callable
from pathlib import Path

import numpy as np
from _docs import Column, publish
from scipy.optimize import least_squares
from scipy.spatial.transform import Rotation

import eulerlab
from eulerlab import ambiguity, so3
from eulerlab.fitting import fit, fit_quaternions, fit_series

sys.path.insert(0, str(Path(__file__).parent))
from bench_cli import run_cli, write_csv  # noqa: E402

_FIRST = """
import time, numpy as np
import eulerlab
from eulerlab.fitting import fit
{preload}
rng = np.random.default_rng(0)
m = eulerlab.so3.random_rotations({n}, rng) + {sigma} * rng.standard_normal(({n}, 3, 3))
t0 = time.perf_counter()
fit(m, "ZYX", method="{method}")
print(time.perf_counter() - t0)
"""


def scipy_loop(m: np.ndarray, seq: str) -> np.ndarray:
    """The peer: one scipy least_squares (LM) per matrix on R = R0 exp(hat(w)), same start."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r0 = eulerlab.compose(np.nan_to_num(eulerlab.decompose(m, seq, invalid="nan", tol=0.25)), seq)
    out = np.empty((len(m), 3))
    for i in range(len(m)):
        def residual(w: np.ndarray, i: int = i) -> np.ndarray:
            return (r0[i] @ Rotation.from_rotvec(w).as_matrix() - m[i]).ravel()

        w = least_squares(residual, np.zeros(3), method="lm", xtol=1e-13, ftol=1e-13).x
        out[i] = eulerlab.decompose(r0[i] @ Rotation.from_rotvec(w).as_matrix(), seq)
    return out


def scipy_robust_loop(m: np.ndarray, loss: str, f_scale: float) -> np.ndarray:
    """The peer of a robust fit with a fixed scale: one scipy least_squares(loss=...) (trust region)
    per matrix on R = R0 exp(hat(w)) from the least-squares rotation R0. Returns the rotations."""
    r0 = so3.project(m)
    out = np.empty_like(r0)
    for i in range(len(m)):
        def residual(w: np.ndarray, i: int = i) -> np.ndarray:
            return (r0[i] @ Rotation.from_rotvec(w).as_matrix() - m[i]).ravel()

        w = least_squares(residual, np.zeros(3), loss=loss, f_scale=f_scale, xtol=1e-13, ftol=1e-13,
                          gtol=1e-13).x
        out[i] = r0[i] @ Rotation.from_rotvec(w).as_matrix()
    return out


def robust_section(n: int, k: int) -> dict[str, dict[str, float]]:
    """Robust fits of n matrices with one entry in each off by 10 to 60 sigma (sigma 0.002)."""
    from eulerlab.fitting._losses import TUNING

    sigma = 0.002
    rng = np.random.default_rng(1)
    m = so3.random_rotations(n, rng) + sigma * rng.standard_normal((n, 3, 3))
    m[np.arange(n), rng.integers(0, 3, n), rng.integers(0, 3, n)] += rng.choice([-1, 1], n) * rng.uniform(
        10, 60, n) * sigma
    print(f"robust fits, {n} matrices with one glitched entry each, {k} runs each (after a first call):")
    med, figures = {}, {}
    for loss in ("huber", "cauchy"):
        fit(m, "ZYX", loss=loss)
        fit(m, "ZYX", loss=loss, sigma=sigma)
        est = [steady(lambda loss=loss: fit(m, "ZYX", loss=loss)) for _ in range(k)]
        given = [steady(lambda loss=loss: fit(m, "ZYX", loss=loss, sigma=sigma)) for _ in range(k)]
        sub = m[: n // 10]
        peer = [steady(lambda loss=loss, sub=sub: scipy_robust_loop(sub, loss, TUNING[loss] * sigma)) * 10
                for _ in range(k)]
        show(f"eulerlab fit loss={loss}, sigma estimated", est, n)
        show(f"eulerlab fit loss={loss}, sigma given", given, n)
        show(f"scipy least_squares(loss={loss}) loop (x10 of {len(sub)})", peer, n)
        med[loss] = statistics.median(peer) / statistics.median(given)
        figures[f"robust, loss={loss}, sigma given ({n:,} rows)"] = {
            "us": statistics.median(given) / n * 1e6, "ratio": med[loss]}
        figures[f"robust, loss={loss}, sigma estimated ({n:,} rows)"] = {"us": statistics.median(est) / n * 1e6}
        ours = fit(sub, "ZYX", loss=loss, sigma=sigma).rotation
        theirs = scipy_robust_loop(sub, loss, TUNING[loss] * sigma)
        dist = so3.geodesic_distance(ours, theirs)
        fitted = np.isfinite(dist)  # rows fit flags (far from a rotation) are not compared
        print(f"  ratio scipy loop / eulerlab (sigma given), {loss}: {med[loss]:.1f}x; "
              f"|R_eulerlab - R_scipy| over {int(fitted.sum())} rows fitted: median {np.median(dist[fitted]):.1e} "
              f"rad, max {dist[fitted].max():.1e}; rows over 1e-6 rad: {int((dist[fitted] > 1e-6).sum())}")
    return figures


def quaternion_section(n: int, k: int, sigma: float) -> dict[str, dict[str, float]]:
    """fit_quaternions of n noisy quaternions against fit of the same n rotations as noisy matrices
    (issue 24's target: within 2x), medians of k runs; the figures for the docs."""
    rng = np.random.default_rng(5)
    q = rng.standard_normal((n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    matrices = eulerlab.quaternion_to_matrix(q, scalar_first=True) + sigma * rng.standard_normal((n, 3, 3))
    quats = q + sigma / math.sqrt(8) * rng.standard_normal((n, 4))  # the same tangent noise
    fq = [steady(lambda: fit_quaternions(quats, "ZYX", sigma=sigma / math.sqrt(8))) for _ in range(k)]
    fm = [steady(lambda: fit(matrices, "ZYX", sigma=sigma)) for _ in range(k)]
    show(f"fit_quaternions, {n:,} quaternions", fq, n)
    show(f"fit, {n:,} matrices", fm, n)
    ratio = statistics.median(fq) / statistics.median(fm)
    print(f"  ratio fit_quaternions / fit        {ratio:8.2f}x  (target <= 2x)")
    return {f"fit_quaternions, {n:,} rows": {"us": statistics.median(fq) / n * 1e6, "fit": ratio}}


def series_section(n: int, k: int, sigma: float) -> dict[str, dict[str, float]]:
    """fit_series of an n-sample trajectory through the lock against fit of the same matrices and against
    the continuity pass sample by sample, medians of k runs; the figures for the docs."""
    rng = np.random.default_rng(6)
    t = np.linspace(-1, 1, n)
    truth = np.column_stack([3 * t, 1.6 * np.cos(2 * t), -2 * t])  # turns, and passes near the lock
    m = eulerlab.compose(truth, "ZYX") + sigma * rng.standard_normal((n, 3, 3))
    angles = fit(m, "ZYX", sigma=sigma).angles

    def loop() -> np.ndarray:
        out = angles.copy()
        for i in range(1, n):
            out[i] = ambiguity.nearest(out[i], "ZYX", out[i - 1])
        return out

    fs = [steady(lambda: fit_series(m, "ZYX", sigma=sigma)) for _ in range(k)]
    fm = [steady(lambda: fit(m, "ZYX", sigma=sigma)) for _ in range(k)]
    lp = [steady(loop) for _ in range(k)]
    show(f"fit_series, {n:,} samples", fs, n)
    show(f"fit, {n:,} matrices", fm, n)
    show("  continuity sample by sample (nearest)", lp, n)
    ratio, loop_ratio = statistics.median(fs) / statistics.median(fm), statistics.median(lp) / statistics.median(fs)
    print(f"  ratio fit_series / fit             {ratio:8.2f}x")
    print(f"  ratio sample-by-sample / fit_series {loop_ratio:7.0f}x")
    return {f"fit_series, {n:,} samples": {"us": statistics.median(fs) / n * 1e6, "fit": ratio, "loop": loop_ratio}}


def first_call(n: int, sigma: float, method: str, cache: Path | None, preload_jax: bool = False) -> float:
    """Seconds of the first fit() in a fresh interpreter (after ``import eulerlab``, and with
    ``preload_jax`` after ``import jax`` too); ``cache``: the EULERLAB_CACHE folder to use (None:
    the jax caches switched off)."""
    env = dict(os.environ)
    env.pop("EULERLAB_NO_JAX_CACHE", None)
    if cache is None:
        env["EULERLAB_NO_JAX_CACHE"] = "1"
    else:
        env["EULERLAB_CACHE"] = str(cache)
    code = _FIRST.format(n=n, sigma=sigma, method=method, preload="import jax" if preload_jax else "")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    return float(out.stdout.split()[-1])


def import_seconds(module: str) -> float:
    """Seconds of ``import module`` in a fresh interpreter."""
    code = f"import time; t0 = time.perf_counter(); import {module}; print(time.perf_counter() - t0)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return float(out.stdout.split()[-1])


def steady(fn: Callable[[], object]) -> float:
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def show(name: str, times: list[float], n: int | None = None, target: str = "") -> None:
    per = f"  {statistics.median(times) / n * 1e6:8.2f} us/fit" if n else " " * 17
    print(f"  {name:46s} {min(times):8.3f} .. {max(times):7.3f} s{per}  {target}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=10_000)
    parser.add_argument("--sigma", type=float, default=0.01)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--csv-rows", type=int, default=1000)
    parser.add_argument("--robust-n", type=int, default=2000)
    parser.add_argument("--quaternion-n", type=int, default=1_000_000)
    parser.add_argument("--series-n", type=int, default=20_000)
    parser.add_argument("--docs", action="store_true", help="add the run to docs/tutorials/fit-matrices.md")
    args = parser.parse_args()
    n, k = args.n, args.repeat
    rng = np.random.default_rng(0)
    m = so3.random_rotations(n, rng) + args.sigma * rng.standard_normal((n, 3, 3))

    print(f"fresh processes (python -c, timed after import eulerlab), {n} matrices, {k} runs each:")
    with tempfile.TemporaryDirectory(prefix="bench-fit-") as tmp:
        first = {
            "closed form (default)": [first_call(n, args.sigma, "auto", Path(tmp)) for _ in range(k)],
            "iterative, no jax cache": [first_call(n, args.sigma, "iterative", None) for _ in range(k)],
        }
        first_call(n, args.sigma, "iterative", Path(tmp))  # fills the persistent cache
        first["iterative, warm persistent jax cache"] = [first_call(n, args.sigma, "iterative", Path(tmp))
                                                         for _ in range(k)]
        first["iterative, warm caches, jax imported first"] = [
            first_call(n, args.sigma, "iterative", Path(tmp), preload_jax=True) for _ in range(k)]
        jax_import = [import_seconds("jax") for _ in range(k)]
        csv = Path(tmp) / "rows.csv"
        write_csv(csv, args.csv_rows)
        cli = [run_cli(csv, Path(tmp) / "out.json")[0] for _ in range(k)]
    show("first fit(), closed form (default)", first["closed form (default)"], target="(target < 0.3 s)")
    show("first fit(), iterative, no jax cache", first["iterative, no jax cache"])
    show("first fit(), iterative, warm jax cache", first["iterative, warm persistent jax cache"],
         target="(target < 1 s)")
    show("  the same, jax imported before the call", first["iterative, warm caches, jax imported first"])
    show("  import jax alone (fresh process)", jax_import)
    show(f"eulerlab fit {args.csv_rows}-row CSV (wall, with start)", cli, target="(target < 2.5 s)")

    fit(m, "ZYX", sigma=args.sigma, method="iterative")  # compile this size class before timing
    runs: dict[str, list[float]] = {
        "eulerlab fit, closed form": [steady(lambda: fit(m, "ZYX", sigma=args.sigma)) for _ in range(k)],
        "eulerlab fit, iterative": [steady(lambda: fit(m, "ZYX", sigma=args.sigma, method="iterative"))
                                    for _ in range(k)],
        "SVD projection + decompose": [steady(lambda: eulerlab.decompose(so3.project(m), "ZYX"))
                                       for _ in range(k)],
        "scipy least_squares loop": [steady(lambda: scipy_loop(m, "ZYX")) for _ in range(k)],
    }
    print(f"steady state (same process, after a first call), {n} matrices, {k} runs each:")
    for name, times in runs.items():
        show(name, times, n)
    med = {name: statistics.median(times) for name, times in runs.items()}
    cf, it, svd, sp = (med[x] for x in runs)
    print(f"  ratio scipy loop / closed form    {sp / cf:8.1f}x  (target >= 100x)")
    print(f"  ratio scipy loop / iterative      {sp / it:8.1f}x")
    print(f"  ratio closed form / SVD           {cf / svd:8.2f}x  (target <= 2x)")
    print(f"  ratio iterative / closed form     {it / cf:8.1f}x")
    res, ite = fit(m, "ZYX", sigma=args.sigma), fit(m, "ZYX", sigma=args.sigma, method="iterative")
    ref, svd_angles = scipy_loop(m[:200], "ZYX"), eulerlab.decompose(so3.project(m), "ZYX")
    print(f"  max |R_closed - R_iterative| = {np.max(np.abs(res.rotation - ite.rotation)):.2e}, "
          f"|R_closed - R_svd| = {np.max(np.abs(res.rotation - eulerlab.compose(svd_angles, 'ZYX'))):.2e}, "
          f"|R_scipy - R_svd| (200 rows) = "
          f"{np.max(np.abs(eulerlab.compose(ref, 'ZYX') - so3.project(m[:200]))):.2e}")
    robust = robust_section(args.robust_n, k)
    quaternions = quaternion_section(args.quaternion_n, k, args.sigma)
    series = series_section(args.series_n, k, args.sigma)
    if args.docs:
        first_of = {name: statistics.median(times) for name, times in first.items()}
        figures = {
            f"closed form (default), {n:,} rows": {"us": cf / n * 1e6, "ratio": sp / cf, "svd": cf / svd,
                                                   "first": first_of["closed form (default)"]},
            f"iterative, {n:,} rows": {"us": it / n * 1e6, "ratio": sp / it, "svd": it / svd,
                                       "first": first_of["iterative, warm persistent jax cache"]},
            "iterative, no jax cache": {"first": first_of["iterative, no jax cache"]},
            f"scipy least_squares loop, {n:,} rows": {"us": sp / n * 1e6},
            **robust,
            **quaternions,
            **series,
            f"`eulerlab fit` of a {args.csv_rows:,}-row CSV (the interpreter's start included)":
                {"first": statistics.median(cli)},
        }
        columns = [Column(key="us", header="per fit", fmt="{:.1f} us"),
                   Column(key="ratio", header="scipy loop / eulerlab", fmt="{:.0f}x"),
                   Column(key="svd", header="/ bare SVD + decompose", fmt="{:.2f}x"),
                   Column(key="first", header="first call, fresh process", fmt="{:.2f} s"),
                   Column(key="fit", header="/ fit of as many matrices", fmt="{:.2f}x"),
                   Column(key="loop", header="sample-by-sample continuity / eulerlab", fmt="{:.0f}x")]
        publish("fit", "make bench-fit BENCH_ARGS=--docs", figures, {key: key for key in figures}, columns,
                first="fit", page=Path(__file__).resolve().parents[1] / "docs" / "tutorials" / "fit-matrices.md",
                note=f"Medians of {k} runs each; sigma = {args.sigma}. The steady-state rows are in one process after "
                     "a first call; the first-call column is `fit()` in a fresh `python -c` after `import eulerlab` "
                     "(the iterative path with jax's persistent cache warm, unless the row says not). The scipy "
                     "loop solves the same tangent residual from the same start; the robust rows' peer is "
                     "`least_squares(loss=...)` at the same fixed scale.")
        print("added the run to docs/tutorials/fit-matrices.md")


if __name__ == "__main__":
    main()
