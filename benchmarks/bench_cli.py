"""``make bench-cli``: ``eulerlab fit FILE --seq ZYX --json out.json`` on 1e5 and 1e6-row CSV files,
side by side with reading the same file with plain numpy.

For each size: a CSV of noisy rotations (timestamp + 9 entries per line, ``%.9g``) is written to a
temporary folder; the CLI runs as a subprocess (wall time including the interpreter start and the
JIT compile; peak RSS of that process alone, via ``getrusage(RUSAGE_CHILDREN)`` in a wrapper
process), twice: as installed (the bulk of the CSV parsed by pyarrow where the dask extra is
installed) and with numpy's parser only, as a base install without pyarrow reads it. Then the file
is read in this process with ``np.loadtxt``, with ``np.fromstring`` on the whole text, with
``np.genfromtxt`` (1e5 rows only: it is slow), and with eulerlab's own reader
(:func:`eulerlab.io.read_matrices`); the CLI's own ``--profile`` line says where its time went (start
and import, read (the time the fit waited for the reader thread, and the thread's own time), fit,
write, table). Targets: 1e6 rows in under 60 s and 1 GB (issue 11), and within 4x the time
``np.loadtxt`` takes to read the same file, measured beside it in the same run (issue 21).

Usage: ``python benchmarks/bench_cli.py [--rows 100000,1000000] [--keep DIR] [--docs]`` (``--docs``
adds the run to the "cli" section of ``docs/performance.md``: :mod:`_docs`)
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from _docs import Column, publish

from eulerlab import so3
from eulerlab.io import read_matrices

#: the target: ``eulerlab fit`` of a CSV with --json within this many times np.loadtxt reading it
TARGET = 4.0

_WRAPPER = """
import resource, subprocess, sys, time
t0 = time.perf_counter()
proc = subprocess.run(sys.argv[1:], capture_output=True, text=True)
wall = time.perf_counter() - t0
usage = resource.getrusage(resource.RUSAGE_CHILDREN)
print(wall, usage.ru_maxrss, proc.returncode, usage.ru_utime + usage.ru_stime)  # ru_maxrss: KiB on Linux
sys.stderr.write(proc.stdout[-2000:] + proc.stderr[-2000:])
"""


def write_csv(path: Path, n: int, seed: int = 0) -> None:
    """``n`` rows: t, then a row-major rotation with N(0, 1e-3) entry noise (rotations drawn from
    the Haar measure), in chunks so that generating 1e6 rows needs little memory."""
    rng = np.random.default_rng(seed)
    with open(path, "w") as fh:
        fh.write("t,r11,r12,r13,r21,r22,r23,r31,r32,r33\n")
        for start in range(0, n, 100_000):
            k = min(100_000, n - start)
            m = so3.random_rotations(k, seed=seed + start) + 1e-3 * rng.standard_normal((k, 3, 3))
            t = 0.01 * np.arange(start, start + k)
            np.savetxt(fh, np.column_stack([t, m.reshape(k, 9)]), delimiter=",", fmt="%.9g")


#: ``eulerlab fit`` with numpy's CSV parser only (as a base install without pyarrow parses the file)
_NUMPY_ONLY = ("import sys; from eulerlab.io import _readers; _readers.PYARROW_CSV = False; "
               "from eulerlab.cli import main; sys.exit(main(sys.argv[1:]))")


def run_cli(path: Path, out: Path, *, numpy_only: bool = False) -> tuple[float, float, int, float, str]:
    """(wall seconds, peak RSS MiB, exit status, CPU seconds, output tail) of ``eulerlab fit`` as a
    subprocess (CPU well below wall x cores means the machine was busy with other work);
    ``numpy_only``: with numpy's CSV parser only."""
    exe = [sys.executable, "-c", _NUMPY_ONLY] if numpy_only else [str(Path(sys.executable).parent / "eulerlab")]
    cmd = [*exe, "fit", str(path), "--seq", "ZYX", "--json", str(out), "--profile"]
    proc = subprocess.run([sys.executable, "-c", _WRAPPER, *cmd], capture_output=True, text=True)
    wall, peak, rc, cpu = proc.stdout.split()
    return float(wall), int(peak) / 1024, int(rc), float(cpu), proc.stderr


def timed(fn: object, *args: object, **kwargs: object) -> float:
    t0 = time.perf_counter()
    fn(*args, **kwargs)  # type: ignore[operator]
    return time.perf_counter() - t0


def fromstring(path: Path) -> np.ndarray:
    """Plain numpy: the whole text, header skipped, lines joined, one C parse."""
    text = path.read_text()
    body = text[text.index("\n") + 1 :]
    return np.fromstring(body.replace("\n", ","), sep=",")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rows", default="100000,1000000", help="comma-separated row counts")
    ap.add_argument("--keep", metavar="DIR", help="keep the generated files and outputs in DIR")
    ap.add_argument("--docs", action="store_true", help="add the run to docs/performance.md")
    args = ap.parse_args()
    folder = Path(args.keep) if args.keep else Path(tempfile.mkdtemp(prefix="bench-cli-"))
    folder.mkdir(parents=True, exist_ok=True)
    results = []
    try:
        for n in (int(x) for x in args.rows.split(",")):
            path = folder / f"rows{n}.csv"
            write_csv(path, n)
            out = folder / f"fit{n}.json"
            wall, peak, rc, cpu, tail = run_cli(path, out)
            if rc != 0:
                raise SystemExit(f"eulerlab fit failed on {n} rows (exit {rc}):\n{tail}")
            written = json.loads(out.read_text())
            if len(written["rows"]) != n:
                raise SystemExit(f"--json holds {len(written['rows'])} rows, expected {n}")
            del written
            profile = next((ln for ln in tail.splitlines() if ln.startswith("profile: ")), "profile: (none)")
            print(f"{n:>9} rows: eulerlab fit --profile: {profile.removeprefix('profile: ')}", flush=True)
            np_wall, np_peak, np_rc, np_cpu, np_tail = run_cli(path, folder / f"fit{n}-numpy.json", numpy_only=True)
            if np_rc != 0:
                raise SystemExit(f"eulerlab fit (numpy's CSV parser) failed on {n} rows (exit {np_rc}):\n{np_tail}")
            if (folder / f"fit{n}-numpy.json").read_bytes() != out.read_bytes():
                raise SystemExit("--json differs between the pyarrow and the numpy CSV parser")
            (folder / f"fit{n}-numpy.json").unlink()
            profile = next((ln for ln in np_tail.splitlines() if ln.startswith("profile: ")), "profile: (none)")
            print(f"{n:>9} rows: numpy's CSV parser only: --profile: {profile.removeprefix('profile: ')}", flush=True)
            t_loadtxt = timed(np.loadtxt, path, delimiter=",", skiprows=1)
            t_fromstring = timed(fromstring, path)
            t_genfromtxt = timed(np.genfromtxt, path, delimiter=",", skip_header=1) if n <= 100_000 else float("nan")
            t_reader = timed(read_matrices, path)
            size = path.stat().st_size / 2**20
            results.append((n, size, wall, cpu, peak, np_wall, np_peak, t_loadtxt, t_fromstring, t_genfromtxt,
                            t_reader))
            print(f"{n:>9} rows ({size:.0f} MiB): eulerlab fit {wall:6.1f} s (CPU {cpu:.1f} s), "
                  f"peak RSS {peak:5.0f} MiB; numpy's CSV parser only {np_wall:6.1f} s (CPU {np_cpu:.1f} s), "
                  f"peak RSS {np_peak:5.0f} MiB | "
                  f"read: np.loadtxt {t_loadtxt:5.2f} s, np.fromstring {t_fromstring:5.2f} s, "
                  f"np.genfromtxt {t_genfromtxt:5.2f} s, eulerlab reader {t_reader:5.2f} s | "
                  f"fit / loadtxt {wall / t_loadtxt:4.1f}x (target <= {TARGET:g}x), numpy only "
                  f"{np_wall / t_loadtxt:4.1f}x, reader / loadtxt {t_reader / t_loadtxt:4.2f}x",
                  flush=True)
    finally:
        if not args.keep:
            shutil.rmtree(folder, ignore_errors=True)
    print()
    print("| rows | file | `eulerlab fit` wall (CPU) | peak RSS | numpy parser only (RSS) | np.loadtxt | np.fromstring "
          "| np.genfromtxt | eulerlab reader | fit / loadtxt | numpy only / loadtxt |")
    print("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for n, size, wall, cpu, peak, np_wall, np_peak, a, b, c, d in results:
        print(f"| {n:.0e} | {size:.0f} MiB | {wall:.1f} s ({cpu:.1f} s) | {peak:.0f} MiB | {np_wall:.1f} s "
              f"({np_peak:.0f} MiB) | {a:.2f} s | {b:.2f} s | {'-' if c != c else f'{c:.2f} s'} | {d:.2f} s | "
              f"{wall / a:.1f}x | {np_wall / a:.1f}x |")
    if args.docs:
        figures = {f"{n:.0e}": {"fit": wall, "rss": peak, "numpy": np_wall, "loadtxt": a, "ratio": wall / a,
                                "numpy_ratio": np_wall / a}
                   for n, size, wall, cpu, peak, np_wall, np_peak, a, b, c, d in results}
        columns = [Column(key="fit", header="`eulerlab fit`", fmt="{:.1f} s"),
                   Column(key="rss", header="peak RSS", fmt="{:.0f} MiB"),
                   Column(key="numpy", header="numpy's parser only", fmt="{:.1f} s"),
                   Column(key="loadtxt", header="`np.loadtxt`", fmt="{:.2f} s"),
                   Column(key="ratio", header="ratio", fmt="{:.1f}x"),
                   Column(key="numpy_ratio", header="ratio, numpy only", fmt="{:.1f}x")]
        publish("cli", "make bench-cli BENCH_ARGS=--docs", figures, {k: k for k in figures}, columns, first="rows",
                note=f"`eulerlab fit FILE --seq ZYX --json OUT` of a CSV of noisy rotations, as a subprocess (the "
                     f"interpreter's start included), beside `np.loadtxt` reading the same file in the same run; "
                     f"target: within {TARGET:g}x.")
        print("added the run to docs/performance.md")


if __name__ == "__main__":
    main()
