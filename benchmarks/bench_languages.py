"""Samples per second through each way in: in-process Python, the isolated Python worker, a C-ABI
shared library (``lib:``) and programs speaking the line protocol (``exec:``), for the same correct
implementation (intrinsic ZYX by eulerlab's threshold-free algorithm: ``eulerlab`` itself in Python,
and the correct template bodies of ``tests/templates/`` in C, C++, Rust and JavaScript).

Per way: rows per second of ``decompose`` and ``compose`` on a batch (20,000 rows; 2,000 for scalar
Python; best of 3), and a whole ``check --seq ZYX`` (budget 4 s for scalar Python; a C library is
always handed whole batches, looped over in its worker): wall time and sampled inputs per second.
Every way must report the same failing families (none). Then a whole check of eulerlab's algorithm
as quaternion functions against the same as matrix functions, in a worker (the quaternion group has
no continuity paths and fewer fixed inputs, hence less work). Run: ``make bench-languages`` (``--docs`` adds
the run to the "languages" section of ``docs/performance.md``: :mod:`_docs`).
"""

from __future__ import annotations

import argparse
import subprocess
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from _docs import Column, publish
from _timing import best

import eulerlab
from eulerlab import adapters, so3
from eulerlab.adapters import templates
from eulerlab.properties import CheckOptions, Target, check, load_target

ROOT = Path(__file__).resolve().parent.parent
BODIES = ROOT / "tests" / "templates"
EXTENSIONS = {"c": "c", "cpp": "cpp", "rust": "rs", "javascript": "js"}
# n rows per call for the C library: the same row functions, looped in C
BATCHED_C = """
#include <stddef.h>
EULERLAB_EXPORT void compose_n(const double *in, double *out, size_t n) {
    for (size_t i = 0; i < n; i++) compose_row(in + 3 * i, out + 9 * i);
}
EULERLAB_EXPORT void decompose_n(const double *in, double *out, size_t n) {
    for (size_t i = 0; i < n; i++) decompose_row(in + 9 * i, out + 3 * i);
}
"""


class OneRowPython:
    """eulerlab's ZYX called one row at a time: what a scalar Python implementation costs."""

    convention = "ZYX"

    def compose(self, angles: Any) -> Any:
        return eulerlab.compose(angles, "ZYX")

    def decompose(self, matrix: Any) -> Any:
        return eulerlab.decompose(matrix, "ZYX")


def _build(lang: str, root: Path) -> templates.Template:
    info = templates.render(lang, "ZYX", root / lang)
    templates.fill(info.source, (BODIES / lang / f"correct.{EXTENSIONS[lang]}").read_text(encoding="utf-8"))
    if lang == "c":
        with open(info.source, "a", encoding="utf-8") as f:
            f.write(BATCHED_C)
    for step in info.build_steps:
        subprocess.run(step, cwd=info.path, check=True, capture_output=True)
    return info


def _ways(root: Path) -> list[tuple[str, Callable[[], Target]]]:
    built = {lang: _build(lang, root) for lang in EXTENSIONS}
    lib = built["c"].target
    return [
        ("python in-process, batched", lambda: load_target(adapters.load("eulerlab"), seq="ZYX")),
        ("python in-process, one row", lambda: load_target(OneRowPython())),
        ("python worker (eulerlab)", lambda: load_target("eulerlab", seq="ZYX")),
        ("lib: C, one row per call", lambda: load_target(lib, seq="ZYX")),
        ("lib: C, --batched", lambda: load_target(lib, seq="ZYX", batched=True, compose="compose_n",
                                                  decompose="decompose_n")),
        ("exec: C++", lambda: load_target(built["cpp"].target, seq="ZYX")),
        ("exec: Rust", lambda: load_target(built["rust"].target, seq="ZYX")),
        ("exec: JavaScript (node)", lambda: load_target(built["javascript"].target, seq="ZYX")),
    ]


#: the same algorithm (eulerlab's kernels) as a matrix target and as a quaternion target, as files for
#: the worker; the quaternion one takes (w, x, y, z)
_MATRIX_TARGET = """import eulerlab
convention, batched = "ZYX", True
def compose(a): return eulerlab.compose(a, "ZYX")
def decompose(m): return eulerlab.decompose(m, "ZYX")
"""
_QUATERNION_TARGET = """import eulerlab
convention, batched, quaternion_layout = "ZYX", True, "wxyz"
def to_quaternion(a): return eulerlab.compose_quaternion(a, "ZYX", scalar_first=True)
def from_quaternion(q): return eulerlab.decompose_quaternion(q, "ZYX", scalar_first=True)
"""


def quaternion_section(root: Path, repeat: int = 9) -> dict[str, dict[str, float]]:
    """A whole check of the quaternion target against one of the matrix target (issue 24's target: at
    most 1.2x), in a worker, 20,000 samples a case; medians of ``repeat`` checks each, the two kinds
    taking turns (a check is about 0.5 s: with 3 runs of one kind after the other, the machine's
    drift moved the ratio between 0.91x and 1.27x on one morning, 2026-12-25)."""
    out: dict[str, dict[str, float]] = {}
    times: dict[str, list[float]] = {"matrix": [], "quaternion": []}
    paths = {}
    for name, text in (("matrix", _MATRIX_TARGET), ("quaternion", _QUATERNION_TARGET)):
        paths[name] = root / f"{name}_target.py"
        paths[name].write_text(text)
    for _ in range(repeat):
        for name, path in paths.items():
            with load_target(str(path)) as target:
                t0 = time.perf_counter()
                report = check(target, options=CheckOptions(budget=4.0))
                times[name].append(time.perf_counter() - t0)
            assert not report.failed, f"the {name} target should pass: {[r.name for r in report.failed]}"
    med = {k: sorted(v)[len(v) // 2] for k, v in times.items()}
    ratio = med["quaternion"] / med["matrix"]
    print(f"check of the same algorithm in a worker: matrix functions {med['matrix']:.2f} s, quaternion functions "
          f"{med['quaternion']:.2f} s: ratio {ratio:.2f}x (target <= 1.2x)")
    out["quaternion check / matrix check (worker)"] = {"check": med["quaternion"], "ratio": ratio}
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--docs", action="store_true", help="add the run to docs/performance.md")
    args = parser.parse_args()
    figures: dict[str, dict[str, float]] = {}
    failing_seen: set[str] = set()
    m = so3.random_rotations(20_000, seed=0)
    a = np.random.default_rng(0).uniform(-1.5, 1.5, (20_000, 3))
    print(f"{'way in':<30} {'load':>7} {'decompose rows/s':>17} {'compose rows/s':>15} {'check':>8} "
          f"{'samples/s':>10}  failing families")
    check(load_target(OneRowPython()), options=CheckOptions(sweep=200, budget=0.2))  # imports and caches, once
    with tempfile.TemporaryDirectory() as tmp:
        for label, load in _ways(Path(tmp)):
            t0 = time.perf_counter()
            target = load()
            t_load = time.perf_counter() - t0
            n = 20_000 if target.batched else 2_000
            rates = [n / best(lambda: getattr(target, which)(x[:n]), 3) for which, x in  # noqa: B023
                     (("decompose", m), ("compose", a))]
            t0 = time.perf_counter()
            report = check(target, options=CheckOptions(budget=4.0))
            t_check = time.perf_counter() - t0
            samples = sum(r.samples for r in report.results)
            failing = ", ".join(sorted(report.failed_families())) or "none"
            print(f"{label:<30} {t_load:6.2f}s {rates[0]:17,.0f} {rates[1]:15,.0f} {t_check:7.2f}s "
                  f"{samples / t_check:10,.0f}  {failing}")
            figures[label] = {"load": t_load, "decompose": rates[0] / 1e3, "compose": rates[1] / 1e3,
                              "check": t_check, "samples": samples / t_check / 1e3}
            failing_seen.add(failing)
            target.close()
        quaternions = quaternion_section(Path(tmp))
    if args.docs:
        columns = [Column(key="load", header="load", fmt="{:.2f} s"),
                   Column(key="decompose", header="decompose (k rows/s)", fmt="{:,.0f}"),
                   Column(key="compose", header="compose (k rows/s)", fmt="{:,.0f}"),
                   Column(key="check", header="a check", fmt="{:.1f} s"),
                   Column(key="samples", header="check (k samples/s)", fmt="{:,.0f}")]
        same = f"every way reported the same failing families: {failing_seen.pop()}" if len(failing_seen) == 1 \
            else f"the ways reported different failing families: {'; '.join(sorted(failing_seen))}"
        figures.update(quaternions)
        columns.append(Column(key="ratio", header="quaternion / matrix check", fmt="{:.2f}x"))
        publish("languages", "make bench-languages BENCH_ARGS=--docs", figures, {k: k for k in figures}, columns,
                first="way in",
                note="The same correct intrinsic ZYX in each language; a batch of 20,000 rows (2,000 one row per "
                     "Python call), best of 3, and a whole `check --seq ZYX` (budget 4 s). In the last run "
                     f"{same}.")
        print("added the run to docs/performance.md")


if __name__ == "__main__":
    main()
