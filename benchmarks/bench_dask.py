"""Dask on one machine (``make bench-dask``): out-of-core decompose and fits from Zarr stores with bounded
memory, against the in-memory numpy path on the same data, and the conformance matrix serially vs on 2
dask workers.

1. A Zarr store of ``--rotations`` (default 1.6e7: 1.15 GB of float64) noisy-free rotations, chunks of
   2**18 rows. ``decompose`` of it as a dask array written to a Zarr store, in a child process: wall
   time and peak RSS; the same rotations decomposed in memory (``np.load`` of the same numbers), in a
   child process: wall time and peak RSS.
2. ``eulerlab fit STORE.zarr --out r.zarr`` of ``--fits`` (default 1e6) noisy matrices (dask's threads,
   and a 2-worker LocalCluster through ``--scheduler``) against ``eulerlab fit FILE.npy --out r.zarr``
   (the in-memory chunked reader): wall time and peak RSS of each command.
3. A small conformance matrix (3 adapters, short budgets) serially and on a 2-worker LocalCluster.

Every figure is from this run, on this machine; ratios are of the same run. ``--docs`` adds the run to
the "dask" section of ``docs/performance.md`` (:mod:`_docs`).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import textwrap
import time
from pathlib import Path

import numpy as np
from _docs import Column, publish

PY = sys.executable
EULERLAB = str(Path(sys.executable).with_name("eulerlab"))


def child(code: str) -> tuple[float, float]:
    """(wall seconds, peak RSS MiB) of ``python -c code`` (timed by the child itself around the work)."""
    script = "import resource, time\n" + textwrap.dedent(code) + (
        "\nprint(time.perf_counter() - T0, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)")
    out = subprocess.run([PY, "-c", script], check=True, capture_output=True, text=True).stdout.split()
    return float(out[-2]), float(out[-1])


def command(argv: list[str]) -> tuple[float, float]:
    """(wall seconds after the interpreter's start, peak RSS MiB) of ``eulerlab ARGV`` run in a child
    process of its own (so that its peak is its own)."""
    return child(f"""
        from eulerlab.cli import main
        T0 = time.perf_counter()
        assert main({argv!r}) == 0
    """)


def make_store(path: Path, n: int, chunk: int, noise: float) -> None:
    import zarr

    import eulerlab

    rng = np.random.default_rng(0)
    group = zarr.open_group(str(path), mode="w")
    arr = group.create_array("matrices", shape=(n, 3, 3), chunks=(chunk, 3, 3), dtype="f8")
    for start in range(0, n, chunk):
        rows = min(chunk, n - start)
        m = eulerlab.compose(rng.uniform(-3, 3, (rows, 3)), "ZYX")
        arr[start:start + rows] = m + noise * rng.standard_normal(m.shape) if noise else m


def du(path: Path) -> int:
    return sum(f.stat().st_size for f in path.rglob("*") if f.is_file())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rotations", type=int, default=16_000_000)
    parser.add_argument("--fits", type=int, default=1_000_000)
    parser.add_argument("--chunk", type=int, default=1 << 18)
    parser.add_argument("--no-matrix", action="store_true")
    parser.add_argument("--no-decompose", action="store_true")
    parser.add_argument("--docs", action="store_true", help="add the run to docs/performance.md")
    args = parser.parse_args()
    figures: dict[str, dict[str, float]] = {}
    with tempfile.TemporaryDirectory(prefix="bench-dask-", dir=os.environ.get("EULERLAB_BENCH_TMP")) as tmp:
        root = Path(tmp)
        store = root / "rotations.zarr"
        if not args.no_decompose:
            figures |= decompose_section(root, store, args)
        figures |= fits_section(root, args)
    if not args.no_matrix:
        figures |= matrix_section()
    if args.docs:
        columns = [Column(key="wall", header="wall", fmt="{:.1f} s"),
                   Column(key="rss", header="peak RSS", fmt="{:,.0f} MiB")]
        publish("dask", "make bench-dask BENCH_ARGS=--docs", figures, {k: k for k in figures}, columns, first="run",
                note=f"decompose: {args.rotations:,} rotations from a Zarr store (chunks of {args.chunk:,} rows), in a "
                     f"child process, against the same numbers loaded into memory; the angles are identical bit for "
                     f"bit. fit: {args.fits:,} noisy matrices, `eulerlab fit ... --out r.zarr`, wall after the "
                     f"start, peak RSS of the command's process; the three outputs' angles are identical bit for "
                     f"bit. matrix: eulerlab, pyglm and transforms3d at budget 1 s.")
        print("added the run to docs/performance.md")


def decompose_section(root: Path, store: Path, args: argparse.Namespace) -> dict[str, dict[str, float]]:
    t0 = time.perf_counter()
    make_store(store, args.rotations, args.chunk, 0.0)
    size = du(store)
    print(f"store: {args.rotations:,} rotations, {size / 2**30:.2f} GiB on disk, chunks of {args.chunk:,} rows "
          f"(written in {time.perf_counter() - t0:.1f} s)")
    lazy = child(f"""
        import dask, dask.array as da, eulerlab
        T0 = time.perf_counter()
        m = da.from_zarr("{store}", component="matrices")
        da.to_zarr(eulerlab.decompose(m, "ZYX"), "{root / 'angles.zarr'}", overwrite=True)
    """)
    eager = child(f"""
        import numpy as np, zarr, eulerlab
        T0 = time.perf_counter()
        m = zarr.open_group("{store}", mode="r")["matrices"][:]
        np.save("{root / 'angles.npy'}", eulerlab.decompose(m, "ZYX"))
    """)
    same = child(f"""
        import numpy as np, zarr
        T0 = time.perf_counter()
        a = zarr.open_array("{root / 'angles.zarr'}", mode="r")[:]
        assert np.array_equal(a, np.load("{root / 'angles.npy'}")), "dask and numpy angles differ"
    """)
    del same
    print("decompose ZYX, store -> store (wall includes reading and writing; child processes):")
    print(f"  dask (threads), from Zarr to Zarr      {lazy[0]:7.2f} s  {args.rotations / lazy[0] / 1e6:6.2f} M rows/s"
          f"  peak RSS {lazy[1]:7.0f} MiB")
    print(f"  numpy in memory, Zarr loaded, to .npy  {eager[0]:7.2f} s  {args.rotations / eager[0] / 1e6:6.2f} "
          f"M rows/s  peak RSS {eager[1]:7.0f} MiB")
    print(f"  ratio dask / numpy wall {lazy[0] / eager[0]:.2f}x; peak RSS dask / store size "
          f"{lazy[1] * 2**20 / size:.2f}x (angles identical bit for bit)")
    return {"decompose, dask from Zarr to Zarr": {"wall": lazy[0], "rss": lazy[1]},
            "decompose, numpy in memory": {"wall": eager[0], "rss": eager[1]}}


def fits_section(root: Path, args: argparse.Namespace) -> dict[str, dict[str, float]]:
    fits = root / "fits.zarr"
    make_store(fits, args.fits, 1 << 14, 0.01)
    npy = root / "fits.npy"
    import zarr

    np.save(npy, zarr.open_group(str(fits), mode="r")["matrices"][:])
    runs = {"npy (chunked reader, in process)": ["fit", str(npy), "--seq", "ZYX", "--table", "none",
                                                 "--out", str(root / "r1.zarr")],
            "zarr (dask threads)": ["fit", str(fits), "--seq", "ZYX", "--table", "none",
                                    "--out", str(root / "r2.zarr")]}
    results = {name: command(argv) for name, argv in runs.items()}
    from distributed import LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=None, silence_logs=40) as cluster:
        results["zarr, 2-worker LocalCluster"] = command(
            ["fit", str(fits), "--seq", "ZYX", "--table", "none", "--out", str(root / "r3.zarr"),
             "--scheduler", cluster.scheduler_address])
    print(f"eulerlab fit of {args.fits:,} noisy matrices to --out r.zarr (wall after the start; peak RSS of the "
          "command's process):")
    for name, (wall, peak) in results.items():
        print(f"  {name:36s} {wall:7.2f} s  {args.fits / wall / 1e3:7.1f} k fits/s  peak RSS {peak:6.0f} MiB")
    a = zarr.open_group(str(root / "r1.zarr"), mode="r")["angles"][:]
    for r in ("r2.zarr", "r3.zarr"):
        b = zarr.open_group(str(root / r), mode="r")["angles"][:]
        assert np.array_equal(a, b, equal_nan=True), f"{r}: angles differ from the .npy fit"
    print("  (the three outputs' angles are identical bit for bit)")
    return {f"fit, {name}": {"wall": wall, "rss": peak} for name, (wall, peak) in results.items()}



def matrix_section() -> dict[str, dict[str, float]]:
    from distributed import Client, LocalCluster

    from eulerlab.conformance._matrix import run_matrix
    from eulerlab.properties import CheckOptions

    names, opts = ["eulerlab", "pyglm", "transforms3d"], CheckOptions(budget=1.0)
    t0 = time.perf_counter()
    run_matrix(names, opts, workers=1)
    serial = time.perf_counter() - t0
    with LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=None, silence_logs=40) as cluster, \
            Client(cluster) as client:
        t0 = time.perf_counter()
        run_matrix(names, opts, client=client)
        dask_wall = time.perf_counter() - t0
    print(f"matrix of {names} (budget 1 s): serial {serial:.1f} s, 2 dask workers {dask_wall:.1f} s "
          f"({serial / dask_wall:.2f}x)")
    return {"matrix, serial": {"wall": serial}, "matrix, 2 dask workers": {"wall": dask_wall}}


if __name__ == "__main__":
    main()
