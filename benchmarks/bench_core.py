"""compose / decompose throughput against scipy, side by side in one run, printed as ratios.

Run with ``make bench`` (or ``python benchmarks/bench_core.py [--n N] [--repeat K] [--docs]``;
``--docs`` adds the run to the "speed" section of ``docs/performance.md``: :mod:`_docs`). Each
contender is timed ``repeat`` times, interleaved, and the best time is kept; ratios are
scipy_time / eulerlab_time (higher is better). eulerlab is timed with its default thread pool and
with ``EULERLAB_NUM_THREADS=1`` semantics (one thread) so both numbers are visible, and with its
numpy kernels (``EULERLAB_KERNELS=numpy``: what runs without the compiled library). The limit is
printed beside them: a memory copy of the matrices (``np.copyto`` into a preallocated array, the
72 MB that decompose reads and compose writes for 1e6 rotations), as eulerlab_time / copy_time.
"""

from __future__ import annotations

import argparse
import json
import os
import time
from collections.abc import Callable

import numpy as np
from _docs import Column, publish
from scipy.spatial.transform import Rotation

import eulerlab
from eulerlab import _backend, _ckernels


def best_of(fns: dict[str, Callable[[], object]], repeat: int) -> dict[str, float]:
    """Best wall time (seconds) of each callable, the calls interleaved round-robin."""
    best = {k: float("inf") for k in fns}
    for _ in range(repeat):
        for k, f in fns.items():
            t0 = time.perf_counter()
            f()
            best[k] = min(best[k], time.perf_counter() - t0)
    return best


def single_threaded(f: Callable[[], object]) -> Callable[[], object]:
    def run() -> object:
        pool = _backend._pool
        _backend._pool = lambda: None  # type: ignore[assignment]
        try:
            return f()
        finally:
            _backend._pool = pool  # type: ignore[assignment]

    return run


def numpy_kernels(f: Callable[[], object]) -> Callable[[], object]:
    """``f`` with eulerlab's numpy kernels (``EULERLAB_KERNELS=numpy``): the path without the C library."""

    def run() -> object:
        before = os.environ.get(_ckernels.KERNELS_ENV)
        os.environ[_ckernels.KERNELS_ENV] = "numpy"
        try:
            return f()
        finally:
            if before is None:
                del os.environ[_ckernels.KERNELS_ENV]
            else:
                os.environ[_ckernels.KERNELS_ENV] = before

    return run


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=1_000_000, help="rotations per call")
    parser.add_argument("--repeat", type=int, default=7)
    parser.add_argument("--seq", default="ZYX")
    parser.add_argument("--json", help="also write the timings here")
    parser.add_argument("--docs", action="store_true", help="add the run to docs/performance.md")
    args = parser.parse_args()

    rng = np.random.default_rng(0)
    angles = rng.uniform(-np.pi, np.pi, (args.n, 3))
    angles[:, 1] *= 0.5
    matrices = Rotation.random(args.n, random_state=1).as_matrix()
    seq = args.seq
    copy_target = np.empty_like(matrices)
    fns = {
        "memory copy (the matrices)": lambda: np.copyto(copy_target, matrices),
        "scipy compose": lambda: Rotation.from_euler(seq, angles).as_matrix(),
        "eulerlab compose": lambda: eulerlab.compose(angles, seq),
        "eulerlab compose (1 thread)": single_threaded(lambda: eulerlab.compose(angles, seq)),
        "eulerlab compose (numpy kernels)": numpy_kernels(lambda: eulerlab.compose(angles, seq)),
        "scipy decompose": lambda: Rotation.from_matrix(matrices).as_euler(seq),
        "eulerlab decompose": lambda: eulerlab.decompose(matrices, seq),
        "eulerlab decompose (1 thread)": single_threaded(lambda: eulerlab.decompose(matrices, seq)),
        "eulerlab decompose (numpy kernels)": numpy_kernels(lambda: eulerlab.decompose(matrices, seq)),
    }
    t = best_of(fns, args.repeat)
    print(f"{args.n:.0e} float64 rotations, seq {seq!r}, best of {args.repeat}, "
          f"{_backend.num_threads()} thread(s) by default; {_ckernels.describe()}")
    for k, v in t.items():
        print(f"  {k:36s} {v * 1e3:9.1f} ms")
    ratios = {}
    for op in ("compose", "decompose"):
        ratios[op] = t[f"scipy {op}"] / t[f"eulerlab {op}"]
        ratios[f"{op} (1 thread)"] = t[f"scipy {op}"] / t[f"eulerlab {op} (1 thread)"]
        ratios[f"{op} (numpy kernels)"] = t[f"scipy {op}"] / t[f"eulerlab {op} (numpy kernels)"]
    for k, v in ratios.items():
        print(f"  ratio scipy / eulerlab, {k:26s} {v:6.1f}x")
    copy = t["memory copy (the matrices)"]
    limits = {op: t[f"eulerlab {op}"] / copy for op in ("compose", "decompose")}
    for k, v in limits.items():
        print(f"  {'eulerlab ' + k + ' / memory copy':43s} {v:6.1f}x  (the limit is ~1x)")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"n": args.n, "seq": seq, "seconds": t, "ratios": ratios, "over_copy": limits}, fh, indent=2)
    if args.docs:
        figures = {op: {"ratio": ratios[op], "one": ratios[f"{op} (1 thread)"], "copy": limits[op],
                        "numpy": ratios[f"{op} (numpy kernels)"], "scipy_ms": t[f"scipy {op}"] * 1e3,
                        "copy_ms": copy * 1e3} for op in ("compose", "decompose")}
        columns = [Column(key="ratio", header=f"scipy / eulerlab ({_backend.num_threads()} threads)", fmt="{:.1f}x"),
                   Column(key="one", header="one thread", fmt="{:.1f}x"),
                   Column(key="copy", header="eulerlab / memory copy", fmt="{:.1f}x"),
                   Column(key="numpy", header="numpy kernels (fallback)", fmt="{:.1f}x"),
                   Column(key="scipy_ms", header="scipy (ms)", fmt="{:.0f}"),
                   Column(key="copy_ms", header="memory copy (ms)", fmt="{:.1f}")]
        publish("core", "make bench BENCH_ARGS=--docs", figures, {"compose": "compose", "decompose": "decompose"},
                columns, first="operation", note=f"{args.n:,} float64 rotations, sequence {seq}, best of "
                f"{args.repeat} per run; {_ckernels.describe().split(' from ')[0]}.")
        print("added the run to docs/performance.md")


if __name__ == "__main__":
    main()
