"""eulerlab's suites against a plain hand-written Hypothesis round-trip suite on the corpus.

The plain suite is what a competent developer writes first: angles from ``floats(-pi, pi)``, the
implementation's own compose then decompose, and the rotations compared to 1e-9 (as matrices, so
that it does not flag equivalent triples); with only a decompose it composes with eulerlab. Each
suite runs on every member of ``tests/corpus``; a member is *killed* when the suite fails on it.
Run with ``make bench-suites``.
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from rich.console import Console
from rich.table import Table

import eulerlab
from eulerlab.properties import check, load_target
from eulerlab.targets._load import Target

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
    members = sorted((ROOT / "tests" / "corpus").glob("*_*.py"))
    members = [m for m in members if not m.name.startswith("_")]
    table = Table(title="Kills on the corpus: eulerlab check vs a plain Hypothesis round-trip suite")
    for col in ("member", "expected", "plain suite", "plain s", "eulerlab check", "eulerlab s"):
        table.add_column(col)
    kills = {"plain": 0, "eulerlab": 0, "eulerlab-right-family": 0}
    n_bugs = 0
    false_alarms = {"plain": 0, "eulerlab": 0}
    for path in members:
        module_name = f"tests.corpus.{path.stem}"
        __import__(module_name)
        expected = getattr(sys.modules[module_name], "EXPECTED_FAMILY", None)
        target = load_target(str(path))
        t0 = time.perf_counter()
        plain = plain_suite(target)
        t_plain = time.perf_counter() - t0
        t0 = time.perf_counter()
        report = check(str(path))
        t_el = time.perf_counter() - t0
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


if __name__ == "__main__":
    main()
