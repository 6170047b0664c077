"""Study: the seed notes' two-axis example, R = Rx(x) Rz(z), from the matrix as printed (4 digits,
slightly non-orthogonal, and with r12 = -0.2598 where -sin 15 deg = -0.2588).

The notes read x = asin(0.5) = 30 deg and z = acos(0.9659) ~ 15 deg (losing z's sign); decompose
reads z from atan2(-r12, r11) = 15.05 deg, using the misprinted entry; the angle-space least-squares
fit uses all nine entries: x = 30.00 deg, z = 15.03 deg, and its residual says how far the printed
matrix is from the XZ family. Writes ``notes_xz.md``.
"""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np

import eulerlab
from eulerlab.examples.notes_formula import XZ_MATRIX as NOTES_XZ_MATRIX
from eulerlab.fitting import fit


def test_notes_xz(study_out: Path) -> None:
    m = NOTES_XZ_MATRIX
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        dec = np.degrees(eulerlab.decompose(m, "XZ"))
    res = fit(m, "XZ")
    x, z = np.degrees(res.angles)
    sx, sz = np.degrees(res.stderr)
    notes = (math.degrees(math.asin(-m[1, 2])), math.degrees(math.acos(m[0, 0])))
    rounding = 0.00005 / math.sqrt(3)  # 4-digit rounding: uniform noise of half a unit in the last digit
    lines = [
        "# The notes' XZ example", "",
        "| method | x (deg) | z (deg) |", "|---|---|---|",
        f"| the notes (asin, acos) | {notes[0]:.4f} | {notes[1]:.4f} |",
        f"| eulerlab.decompose | {dec[0]:.4f} | {dec[1]:.4f} |",
        f"| eulerlab.fitting.fit | {x:.4f} +- {sx:.4f} | {z:.4f} +- {sz:.4f} |", "",
        f"residual |M - R_fit|_F = {res.residual:.2e} (4-digit rounding alone would give about "
        f"{rounding * math.sqrt(7):.1e}): the misprinted r12 dominates.",
    ]
    (study_out / "notes_xz.md").write_text("\n".join(lines) + "\n")
    assert abs(x - 30) < 0.01 and abs(z - 15) < 0.05, f"fit: x = {x}, z = {z}"
    assert abs(dec[1] - 15.05) < 0.01, "decompose reads z from the misprinted r12"
    assert res.residual > 5 * rounding * math.sqrt(7), "the printed matrix is off the XZ family (r12)"
