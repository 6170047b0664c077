"""``make bench-install``: what ``pip install eulerlab`` costs, the core and each extra, in fresh venvs.

The wheel is built once (``pip wheel --no-deps``); then for each of ``eulerlab`` (the core),
``eulerlab[fit]``, ``eulerlab[plots]``, ``eulerlab[dask]``, ``eulerlab[ulog,ros]``, ``eulerlab[all]``
and ``eulerlab[fit,plots]``
(what the core was before the extras were split off) a new venv is made and
the wheel installed into it with its dependencies from the package index. Printed per install: the
wall time of ``pip install`` (with pip's cache as this machine has it: say whether it was warm), the size
of the venv's site-packages (``du``, apparent bytes of the files), the number of distributions, the
largest five, and whether ``eulerlab check scipy --seq ZYX`` runs in it.

Usage: ``python benchmarks/bench_install.py [--only core fit ...] [--keep DIR] [--docs]`` (``--docs``
writes the table into ``docs/performance.md``, dated: :mod:`_docs`)
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from _docs import write_section

ROOT = Path(__file__).resolve().parents[1]
#: name -> the extras; "fit,plots" is what the core held before the split (version 0.2's dependencies)
INSTALLS = {"core": "", "fit": "[fit]", "plots": "[plots]", "dask": "[dask]", "logs": "[ulog,ros]", "all": "[all]",
            "fit,plots": "[fit,plots]"}

_SIZES = """
import importlib.metadata as md, json, os, sys
sizes = {}
for d in md.distributions():
    total = 0
    for f in d.files or []:
        p = f.locate()
        if os.path.isfile(p):
            total += os.path.getsize(p)
    sizes[d.metadata["Name"]] = total
print(json.dumps(sizes))
"""


def _du(path: Path) -> int:
    return sum(p.stat().st_size for p in path.rglob("*") if p.is_file() and not p.is_symlink())


def _wheel(out: Path) -> Path:
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--quiet", "--no-deps", "-w", str(out), str(ROOT)],
                   check=True)
    return next(out.glob("eulerlab-*.whl"))


@dataclass(frozen=True, kw_only=True)
class Install:
    """What one install cost: pip's wall time, the bytes it added, its distributions (the five
    largest with their bytes) and the exit status of ``eulerlab check scipy --seq ZYX`` in it."""

    seconds: float
    size: int
    dists: int
    largest: list[tuple[str, int]]
    check_exit: int


def _one(name: str, wheel: Path, folder: Path) -> Install:
    venv = folder / f"venv-{name}"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    py = venv / "bin" / "python"
    subprocess.run([str(py), "-m", "pip", "install", "--quiet", "--upgrade", "pip"], check=True)
    site = Path(subprocess.run([str(py), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                               check=True, capture_output=True, text=True).stdout.strip())
    before = _du(site)  # what the venv comes with (pip, setuptools)
    there = set(json.loads(subprocess.run([str(py), "-c", _SIZES], check=True, capture_output=True, text=True).stdout))
    t0 = time.perf_counter()
    subprocess.run([str(py), "-m", "pip", "install", "--quiet", f"{wheel}{INSTALLS[name]}"], check=True)
    seconds = time.perf_counter() - t0
    sizes = json.loads(subprocess.run([str(py), "-c", _SIZES], check=True, capture_output=True, text=True).stdout)
    sizes = {name: size for name, size in sizes.items() if name not in there}
    check = subprocess.run([str(venv / "bin" / "eulerlab"), "check", "scipy", "--seq", "ZYX"], capture_output=True,
                           text=True, cwd=folder)
    return Install(seconds=seconds, size=_du(site) - before, dists=len(sizes),
                   largest=sorted(sizes.items(), key=lambda kv: -kv[1])[:5], check_exit=check.returncode)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", nargs="+", choices=list(INSTALLS), default=list(INSTALLS),
                        help="which installs (default: all seven)")
    parser.add_argument("--keep", type=Path, help="keep the venvs in this folder")
    parser.add_argument("--docs", action="store_true", help="write the table into docs/performance.md")
    args = parser.parse_args()
    folder = args.keep or Path(tempfile.mkdtemp(prefix="eulerlab-install-"))
    folder.mkdir(parents=True, exist_ok=True)
    try:
        wheel = _wheel(folder / "dist")
        print(f"wheel: {wheel.name} ({wheel.stat().st_size / 1e6:.2f} MB)")
        print(f"{'install':20s} {'pip install':>12s} {'site-packages':>14s} {'dists':>6s}  check  largest")
        rows = ["| install | `pip install` | site-packages | distributions | largest (MB) | `eulerlab check` |",
                "|---|---|---|---|---|---|"]
        for name in args.only:
            r = _one(name, wheel, folder)
            largest = ", ".join(f"{n} {b / 1e6:.0f}" for n, b in r.largest)
            ok = "runs" if r.check_exit in (0, 1) else "FAILED"
            print(f"{'eulerlab' + INSTALLS[name]:20s} {r.seconds:10.1f} s {r.size / 1e6:11.0f} MB {r.dists:6d}  {ok}   "
                  f"{largest}")
            rows.append(f"| `eulerlab{INSTALLS[name]}` | {r.seconds:.1f} s | {r.size / 1e6:.0f} MB | {r.dists} | "
                        f"{largest} | {ok} |")
        if args.docs:
            write_section("install", "make bench-install", "\n".join(rows) + "\n\nA fresh venv per install, pip's "
                          "cache as the machine has it; `eulerlab[fit,plots]` is what the core held before the "
                          "extras were split off.")
            print("wrote the table into docs/performance.md")
    finally:
        if args.keep is None:
            shutil.rmtree(folder, ignore_errors=True)


if __name__ == "__main__":
    main()
