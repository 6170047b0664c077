"""eulerlab's suites against a plain hand-written Hypothesis round-trip suite on the corpus.

The plain suite is what a competent developer writes first: angles from ``floats(-pi, pi)``, the
implementation's own compose then decompose, and the rotations compared to 1e-9 (as matrices, so
that it does not flag equivalent triples); with only a decompose it composes with eulerlab. Each
suite runs on every member of ``tests/corpus``; a member is *killed* when the suite fails on it.
Run with ``make bench-suites`` (``--docs`` adds the run to the "suites" section of
``docs/performance.md``: :mod:`_docs`).
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np
from _docs import Column, publish
from hypothesis import given, settings
from hypothesis import strategies as st
from rich.console import Console
from rich.table import Table

import eulerlab
from eulerlab.properties import Target, check, load_target

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def plain_suite(target: Target) -> bool:
    """True when the plain round-trip suite fails on the target (it is killed)."""
    n = target.conv.n_axes
    seq = target.seq
    if target.decompose_fn is None:
        return False  # a round-trip suite needs a decompose

    @settings(max_examples=200, deadline=None, database=None)
    @given(st.lists(st.floats(-math.pi, math.pi), min_size=n, max_size=n))
    def round_trip(a: list[float]) -> None:
        angles = np.array([a])
        if target.compose_fn is not None:
            m = target.compose(angles).values
        else:
            m = eulerlab.compose(angles, seq)
        back = target.decompose(m)
        assert not back.errors[0], back.errors[0]
        again = target.compose(back.values).values if target.compose_fn is not None else \
            eulerlab.compose(back.values, seq)
        assert np.allclose(again, m, atol=1e-9, rtol=0)

    try:
        round_trip()
    except Exception:  # noqa: BLE001 - any failure is a kill
        return True
    return False


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--docs", action="store_true", help="add the run to docs/performance.md")
    args = parser.parse_args()
    members = sorted((ROOT / "tests" / "corpus").glob("*_*.py"))
    members = [m for m in members if not m.name.startswith("_")]
    table = Table(title="Kills on the corpus: eulerlab check vs a plain Hypothesis round-trip suite")
    for col in ("member", "expected", "plain suite", "plain s", "eulerlab check", "eulerlab s"):
        table.add_column(col)
    kills = {"plain": 0, "eulerlab": 0, "eulerlab-right-family": 0}
    n_bugs = 0
    false_alarms = {"plain": 0, "eulerlab": 0}
    seconds: dict[str, list[float]] = {"plain": [], "eulerlab": []}
    for path in members:
        module_name = f"tests.corpus.{path.stem}"
        __import__(module_name)
        expected = getattr(sys.modules[module_name], "EXPECTED_FAMILY", None)
        with load_target(str(path)) as target:
            t0 = time.perf_counter()
            plain = plain_suite(target)
            t_plain = time.perf_counter() - t0
        t0 = time.perf_counter()
        report = check(str(path))
        t_el = time.perf_counter() - t0
        seconds["plain"].append(t_plain)
        seconds["eulerlab"].append(t_el)
        ours = report.exit_code == 1
        fams = report.failed_families()
        if expected is None:
            false_alarms["plain"] += plain
            false_alarms["eulerlab"] += ours
        else:
            n_bugs += 1
            kills["plain"] += plain
            kills["eulerlab"] += ours
            kills["eulerlab-right-family"] += expected in fams
        verdict = ("caught in " + ", ".join(sorted(fams))) if ours else "passes"
        table.add_row(path.stem, expected or "(correct)", "killed" if plain else "passes", f"{t_plain:.2f}",
                      verdict, f"{t_el:.2f}")
    console = Console(width=160)
    console.print(table)
    console.print(f"buggy members: {n_bugs}; killed by the plain suite: {kills['plain']}; by eulerlab check: "
                  f"{kills['eulerlab']} ({kills['eulerlab-right-family']} in the expected family)")
    plain_fa, ours_fa = false_alarms["plain"], false_alarms["eulerlab"]
    console.print(f"false alarms on correct members: plain {plain_fa}, eulerlab {ours_fa}")
    if args.docs:
        figures = {suite: {"caught": kills[suite], "false_alarms": false_alarms[suite], "fastest": min(seconds[suite]),
                           "slowest": max(seconds[suite]), "total": sum(seconds[suite])} for suite in seconds}
        figures["eulerlab"]["right_family"] = kills["eulerlab-right-family"]  # the plain suite has no families
        labels = {"eulerlab": "`eulerlab check`",
                  "plain": "a plain Hypothesis round-trip suite (`floats(-pi, pi)`, tolerance 1e-9)"}
        correct = len(members) - n_bugs
        columns = [Column(key="caught", header=f"buggy members caught (of {n_bugs})", fmt="{:.0f}"),
                   Column(key="right_family", header="in the expected family", fmt="{:.0f}"),
                   Column(key="false_alarms", header=f"false alarms (of {correct})", fmt="{:.0f}"),
                   Column(key="fastest", header="fastest member", fmt="{:.1f} s"),
                   Column(key="slowest", header="slowest member", fmt="{:.1f} s"),
                   Column(key="total", header="all members", fmt="{:.0f} s")]
        publish("suites", "make bench-suites BENCH_ARGS=--docs", figures, labels, columns, first="suite",
                note=f"Each suite on every member of `tests/corpus` ({n_bugs} implementations with one realistic bug "
                     f"each, {correct} correct), `eulerlab check` at its default budget; a member is caught when "
                     "the suite fails on it.")
        print("added the run to docs/performance.md")


if __name__ == "__main__":
    main()
