"""The content of ``eulerlab demo`` (the core tour) and ``eulerlab conventions``."""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence

import numpy as np
from rich.console import Console
from rich.table import Table

from . import ambiguity, compose, decompose
from .conventions import PRESETS, SEQUENCES, convention

#: The seed notes' worked XZ example, as printed there (4 digits: slightly non-orthogonal).
NOTES_XZ_MATRIX = np.array(
    [[0.9659, -0.2598, 0.0], [0.2241, 0.8365, -0.5], [0.1294, 0.4830, 0.8660]]
)


def _fmt_angle(v: float) -> str:
    return {0.0: "0", math.pi: "pi", -math.pi: "-pi", math.pi / 2: "pi/2", -math.pi / 2: "-pi/2"}[v]


def _fmt_range(lo: float, hi: float) -> str:
    return f"[{_fmt_angle(lo)}, {_fmt_angle(hi)}]"


def conventions_table(seqs: Sequence[str] = ()) -> Table:
    """A rich table of conventions (all 24 and the presets when ``seqs`` is empty)."""
    names = list(seqs) or [*SEQUENCES, *PRESETS]
    table = Table(title="Euler conventions", show_lines=False)
    for col in ("seq", "kind", "type", "lock (middle angle)", "ranges", "counterpart"):
        table.add_column(col)
    for name in names:
        c = convention(name)
        locks = ", ".join(_fmt_angle(v) for v in c.lock_values) or "none"
        label = c.seq if c.name == c.seq else f"{c.name} ({c.seq})"
        table.add_row(
            label,
            "intrinsic" if c.intrinsic else "extrinsic",
            c.kind,
            locks,
            " ".join(_fmt_range(*r) for r in c.ranges),
            f"{c.counterpart.seq} (angles reversed)",
        )
    return table


def _err(a: np.ndarray, b: np.ndarray) -> str:
    return f"{float(np.max(np.abs(a - b))):.1e}"


def run_tour(console: Console) -> None:
    """Print the tour: conventions, the notes' lock case and their mistakes, near-lock accuracy,
    and the notes' XZ example."""
    console.rule("[bold]eulerlab: a tour of the core")
    console.print(conventions_table(["ZYX", "xyz", "ZXZ", "XZ", "notes", "aerospace"]))

    console.rule("The notes' euler(alpha, theta, beta) = Rz(beta) Ry(theta) Rx(alpha) at gimbal lock")
    notes = convention("notes")
    console.print(f"preset 'notes' = {notes}; alpha = 0.5, beta = 0.2 rad; theta = +-90 deg exactly")
    table = Table()
    for col in ("theta", "fixed", "eulerlab decompose", "recon err", "notes' formula", "recon err"):
        table.add_column(col)
    for theta in (math.pi / 2, -math.pi / 2):
        # composed in degrees: cos(90 deg) is exactly 0 (cos(fl(pi/2)) would be 6e-17)
        r = compose([math.degrees(0.5), math.degrees(theta), math.degrees(0.2)], notes, degrees=True)
        fam = ambiguity.lock_family([0.5, theta, 0.2], notes)
        ours = decompose(r, notes)
        # the notes: beta = 0 and alpha = atan2(r12, r13) (right at +pi/2, wrong at -pi/2)
        alpha_notes = math.atan2(r[0, 1], r[0, 2])
        theirs = np.array([alpha_notes, theta, 0.0])
        table.add_row(
            f"{theta:+.4f}", f"{fam.fixed} = {fam.value:.3f}",
            np.array2string(ours, precision=3), _err(compose(ours, notes), r),
            np.array2string(theirs, precision=3), _err(compose(theirs, notes), r),
        )
    console.print(table)
    console.print(
        "At theta = -pi/2 the notes' alpha = atan2(r12, r13) is off by pi: it must be "
        "atan2(-r12, -r13). eulerlab needs no case split: its lock split (default: third angle 0, "
        "as the notes) is a documented policy, lock='first' or 'split' chooses another."
    )
    a, t, b = 0.4, 0.3, -0.7
    r = compose([a, t, b], notes)
    typo = math.sin(a) * math.cos(t) * math.cos(b) - math.cos(a) * math.sin(b)
    right = math.sin(a) * math.sin(t) * math.cos(b) - math.cos(a) * math.sin(b)
    console.print(
        f"The notes' expanded r12 reads s_alpha c_theta c_beta - c_alpha s_beta = {typo:.6f}; the "
        f"matrix has r12 = {r[0, 1]:.6f} = s_alpha s_theta c_beta - c_alpha s_beta = {right:.6f}."
    )

    console.rule("Near the lock: no threshold, no accuracy loss")
    from scipy.spatial.transform import Rotation

    table = Table()
    for col in ("distance to lock", "eulerlab recon err", "scipy recon err"):
        table.add_column(col)
    for d in (1e-4, 1e-8, 1e-12, 1e-16):
        r = compose([0.3, math.pi / 2 - d, -1.1], "ZYX")
        ours = compose(decompose(r, "ZYX"), "ZYX")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            theirs = Rotation.from_euler("ZYX", Rotation.from_matrix(r).as_euler("ZYX")).as_matrix()
        table.add_row(f"{d:.0e}", _err(ours, r), _err(theirs, r))
    console.print(table)

    console.rule("The notes' two-axis example: R_XZ = Rx(x) Rz(z)")
    console.print(np.array2string(NOTES_XZ_MATRIX, precision=4))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        x, z = decompose(NOTES_XZ_MATRIX, "XZ", degrees=True)
    console.print(f"eulerlab decompose(R, 'XZ', degrees=True) -> x = {x:.3f} deg, z = {z:.3f} deg")
    for w in caught:
        console.print(f"[yellow]warning:[/] {w.message}", highlight=False)
    mirrored = compose([30.0, -15.0], "XZ", degrees=True)
    z_acos = math.degrees(math.acos(mirrored[0, 0]))
    z_ours = decompose(mirrored, "XZ", degrees=True)[1]
    console.print(
        f"For z = -15 deg the notes' z = acos(r11) gives {z_acos:+.1f} deg (the sign is lost); "
        f"eulerlab (atan2(-r12, r11)) gives {z_ours:+.1f} deg."
    )
