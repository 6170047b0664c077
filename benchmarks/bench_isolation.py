"""What isolation costs: the same implementations called in this process and in their worker
process (``load_target(spec, isolate=False)`` vs the default), side by side in one run.

Per target: one batch call of 20,000 matrices (decompose) and 20,000 angle triples (compose),
best of 5, and a whole ``check`` of one convention; the findings must be the same both ways.
Run: ``make bench-isolation`` (or ``python benchmarks/bench_isolation.py [--docs]``; ``--docs`` adds
the run to the "isolation" section of ``docs/performance.md``: :mod:`_docs`).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
from _docs import Column, publish
from _timing import best

from eulerlab import so3
from eulerlab.properties import CheckOptions, check, load_target

ROOT = Path(__file__).resolve().parent.parent
TARGETS = [("eulerlab", "ZYX"), ("scipy", "ZYX"), (str(ROOT / "tests/corpus/correct_zxz_batched.py"), None),
           (str(ROOT / "tests/corpus/correct_zyx_scalar.py"), None)]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--docs", action="store_true", help="add the run to docs/performance.md")
    args = parser.parse_args()
    figures: dict[str, dict[str, float]] = {}
    all_same = True
    m = so3.random_rotations(20_000, seed=0)
    a = np.random.default_rng(0).uniform(-1.5, 1.5, (20_000, 3))
    print(f"{'target':<28} {'call':<10} {'in-process':>12} {'isolated':>12} {'ratio':>7}")
    for spec, seq in TARGETS:
        label = Path(spec).name if "/" in spec else f"{spec}:{seq}"
        t0 = time.perf_counter()
        isolated = load_target(spec, seq=seq)
        start = time.perf_counter() - t0
        local = load_target(spec, seq=seq, isolate=False)
        n = 20_000 if local.batched else 2_000
        row = figures[f"{label} ({n:,} rows)"] = {"start": start}
        for which, x in (("decompose", m[:n]), ("compose", a[:n])):
            t_local = best(lambda: getattr(local, which)(x))  # noqa: B023
            t_iso = best(lambda: getattr(isolated, which)(x))  # noqa: B023
            row[f"{which}_local"], row[f"{which}_extra"] = t_local * 1e3, (t_iso - t_local) * 1e3
            row[f"{which}_ratio"] = t_iso / t_local
            print(f"{label:<28} {which + f' {n}':<10} {t_local * 1e3:10.2f}ms {t_iso * 1e3:10.2f}ms "
                  f"{t_iso / t_local:6.2f}x")
        opts = CheckOptions(sweep=20_000, budget=4.0)
        t0 = time.perf_counter()
        r_local = check(local, options=opts)
        t_local = time.perf_counter() - t0
        t0 = time.perf_counter()
        r_iso = check(isolated, options=opts)
        t_iso = time.perf_counter() - t0
        same = [(r.name, r.status) for r in r_local.results] == [(r.name, r.status) for r in r_iso.results]
        row["check_local"], row["check_iso"] = t_local, t_iso
        all_same = all_same and same
        print(f"{label:<28} {'check':<10} {t_local:11.2f}s {t_iso:11.2f}s {t_iso / t_local:6.2f}x  "
              f"(worker start {start:.2f} s; same findings: {same})")
        isolated.close()
    if args.docs:
        columns = [Column(key="decompose_local", header="decompose in-process", fmt="{:.2f} ms"),
                   Column(key="decompose_extra", header="isolated: more", fmt="{:.2f} ms"),
                   Column(key="decompose_ratio", header="ratio", fmt="{:.2f}x"),
                   Column(key="compose_ratio", header="compose ratio", fmt="{:.2f}x"),
                   Column(key="check_local", header="a check in-process", fmt="{:.2f} s"),
                   Column(key="check_iso", header="isolated", fmt="{:.2f} s"),
                   Column(key="start", header="worker start", fmt="{:.2f} s")]
        publish("isolation", "make bench-isolation BENCH_ARGS=--docs", figures, {k: k for k in figures}, columns,
                first="target (batch)",
                note="One batch call, best of 5, and a whole one-convention check (sweep 20,000, budget 4 s), in "
                     "this process and in the target's worker. In the last run the findings were "
                     + ("the same both ways." if all_same else "NOT the same both ways."))
        print("added the run to docs/performance.md")


if __name__ == "__main__":
    main()
