"""1e4 three-axis fits, side by side in one run: eulerlab.fitting.fit (optimistix, vmapped) against a
``scipy.optimize.least_squares`` loop on the same tangent residual and start, and against the
closed-form SVD projection (numpy, batched). Printed as ratios (``make bench-fit``)."""

from __future__ import annotations

import argparse
import time
import warnings

import numpy as np
from scipy.optimize import least_squares
from scipy.spatial.transform import Rotation

import eulerlab
from eulerlab import so3
from eulerlab.fitting import fit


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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=10_000)
    parser.add_argument("--sigma", type=float, default=0.01)
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    m = so3.random_rotations(args.n, rng) + args.sigma * rng.standard_normal((args.n, 3, 3))
    t0 = time.perf_counter()
    fit(m, "ZYX", sigma=args.sigma)  # the first call of a size class compiles: timed apart
    print(f"  first call (jit compile + fit)  {time.perf_counter() - t0:8.3f} s")
    times = {}
    t0 = time.perf_counter()
    res = fit(m, "ZYX", sigma=args.sigma)
    times["eulerlab fit"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    svd = eulerlab.decompose(so3.project(m), "ZYX")
    times["SVD projection + decompose"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    ref = scipy_loop(m, "ZYX")
    times["scipy least_squares loop"] = time.perf_counter() - t0
    for k, v in times.items():
        print(f"  {k:30s} {v:8.3f} s  {v / args.n * 1e6:8.1f} us/fit")
    print(f"  ratio scipy loop / eulerlab        {times['scipy least_squares loop'] / times['eulerlab fit']:6.1f}x"
          "  (target >= 50x)")
    print(f"  ratio eulerlab / SVD               {times['eulerlab fit'] / times['SVD projection + decompose']:6.1f}x"
          "  (target <= 10x)")
    agree = np.max(np.abs(eulerlab.compose(res.angles, "ZYX") - eulerlab.compose(svd, "ZYX")))
    print(f"  max |R_fit - R_svd| = {agree:.2e}; scipy vs svd: "
          f"{np.max(np.abs(eulerlab.compose(ref, 'ZYX') - eulerlab.compose(svd, 'ZYX'))):.2e}")


if __name__ == "__main__":
    main()
