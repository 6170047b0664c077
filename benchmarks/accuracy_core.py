"""Worst round-trip error max |compose(decompose(R)) - R| per convention family and case, beside
scipy's on the same matrices (``make accuracy``; ``--n`` matrices per convention and case; ``--docs`` adds
the worst per case over the 24 conventions to the "accuracy" section of ``docs/performance.md``:
:mod:`_docs`)."""

from __future__ import annotations

import argparse
import sys
import warnings
import zlib
from pathlib import Path

import numpy as np
from _docs import Column, publish
from rich.console import Console
from rich.table import Table
from scipy.spatial.transform import Rotation

import eulerlab
from eulerlab.conventions import SEQUENCES, convention

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from tests.cases import CASES  # noqa: E402  (the test-suite's case generators, one definition)


def family(seq: str) -> str:
    c = convention(seq)
    return f"{'intrinsic' if c.intrinsic else 'extrinsic'} {c.kind}"


def recon(matrices: np.ndarray, seq: str) -> float:
    back = eulerlab.compose(eulerlab.decompose(matrices, seq), seq)
    return float(np.max(np.abs(back.astype(np.float64) - matrices)))


def scipy_recon(matrices: np.ndarray, seq: str) -> float:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # scipy warns at the lock
        rot = Rotation.from_matrix(matrices)
        back = Rotation.from_euler(seq, rot.as_euler(seq)).as_matrix()
    return float(np.max(np.abs(back - matrices)))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=20_000)
    parser.add_argument("--docs", action="store_true", help="add the run to docs/performance.md")
    args = parser.parse_args()
    worst: dict[tuple[str, str, str], float] = {}
    for seq in SEQUENCES:
        for case, make in CASES.items():
            m64 = make(convention(seq), np.random.default_rng(zlib.crc32(f"{seq}-{case}".encode())), args.n)
            for label, value in (
                ("eulerlab f64", recon(m64, seq)),
                ("eulerlab f32", recon(m64.astype(np.float32), seq)),
                ("scipy f64", scipy_recon(m64, seq)),
            ):
                key = (family(seq), case, label)
                worst[key] = max(worst.get(key, 0.0), value)
    table = Table(title=f"max |compose(decompose(R)) - R|, {args.n} matrices per convention and case")
    table.add_column("family")
    table.add_column("case")
    for label in ("eulerlab f64", "eulerlab f32", "scipy f64"):
        table.add_column(label, justify="right")
    for fam in sorted({k[0] for k in worst}):
        for case in CASES:
            table.add_row(fam, case, *(f"{worst[(fam, case, lab)]:.2e}" for lab in
                                       ("eulerlab f64", "eulerlab f32", "scipy f64")))
    Console(width=120).print(table)
    if args.docs:
        labels = ("eulerlab f64", "eulerlab f32", "scipy f64")
        figures = {case: {lab: max(v for k, v in worst.items() if k[1] == case and k[2] == lab) for lab in labels}
                   for case in CASES}
        figures["all"] = {lab: max(row[lab] for row in figures.values()) for lab in labels}
        columns = [Column(key="eulerlab f64", header="eulerlab, float64", fmt="{:.1e}"),
                   Column(key="eulerlab f32", header="eulerlab, float32", fmt="{:.1e}"),
                   Column(key="scipy f64", header="scipy, float64", fmt="{:.1e}")]
        publish("accuracy", "make accuracy BENCH_ARGS=--docs", figures,
                {**{case: case for case in CASES}, "all": "**all cases**"}, columns, first="case",
                note=f"max |compose(decompose(R)) - R| over {args.n:,} matrices per convention and case, the worst "
                     "of the 24 three-axis conventions; float32 is the same matrices rounded to float32 (targets: "
                     "1.5e-15 in float64, 1e-6 in float32).")
        print("added the run to docs/performance.md")


if __name__ == "__main__":
    main()
