"""``eulerlab explore``, ``eulerlab conventions`` and ``eulerlab demo``."""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable, Sequence

import numpy as np
from rich.console import Console
from rich.table import Table

from .. import _args, ambiguity, so3
from .._extras import available, require
from .._rotations import compose, decompose
from ..conventions import PRESETS, SEQUENCES, convention
from ..io import check_outputs, say, wrote

Command = Callable[[str, str], argparse.ArgumentParser]
#: the figure ``eulerlab explore`` writes where matplotlib is installed and ``--plot`` is not given
EXPLORE_PLOT = "explore.png"


def add_commands(command: Command) -> None:
    """Declare the commands of this module on the parser."""
    p = command("explore", "the non-uniqueness class and the swing of the angles at a distance from the lock")
    p.add_argument("--seq", required=True, help="a three-axis sequence")
    where = p.add_mutually_exclusive_group(required=True)
    where.add_argument("--middle", type=float, help="the middle angle (radians unless --degrees); the outer angles "
                                                    "are 0.4 and -0.7 rad")
    where.add_argument("--angles", metavar="A1,A2,A3", help="the three angles (radians unless --degrees)")
    p.add_argument("--degrees", action="store_true", help="--middle or --angles is in degrees")
    p.add_argument("--plot", metavar="PATH", help=f"the figure (default {EXPLORE_PLOT}; without the plots extra "
                                                  "none unless asked for)")
    p.set_defaults(func=explore)
    p = command("conventions", "list Euler conventions: kind, lock, ranges, counterpart")
    p.add_argument("seq", nargs="*", help="sequences or presets to show (default: all 24 and the presets)")
    p.set_defaults(func=conventions)
    p = command("demo", "check the notes' formulas, scipy and one more library, fit, sample: an HTML report")
    p.add_argument("-o", "--out", metavar="PATH", default="report", help="the report directory (default report/)")
    p.add_argument("--library", metavar="NAME", help="the third-party library to check besides scipy "
                                                     "(default: the first installed of transforms3d, ...)")
    p.add_argument("--budget", type=float, default=4.0,
                   help="seconds per convention for scalar implementations (default 4)")
    p.add_argument("--samples", type=int, metavar="N",
                   help="samples per case of every property of each check (default: what --budget allows for "
                        "scalar implementations, 20,000 for batched ones)")
    p.add_argument("--seed", type=int, default=0,
                   help="seed of the checks' samples and of the posterior's sampler (default 0; the data are fixed)")
    p.set_defaults(func=demo)


def conventions(args: argparse.Namespace, console: Console) -> int:
    """``eulerlab conventions [SEQ ...]``."""
    console.print(conventions_table(args.seq))
    return 0


def demo(args: argparse.Namespace, console: Console) -> int:
    """``eulerlab demo``: writes the report and prints where it is."""
    from ._demo import run_demo

    require("fit", "eulerlab demo (its fits and posterior)")
    require("plots", "eulerlab demo (its report's figures)")

    if args.samples is not None:
        _args.count("--samples", args.samples)
    _args.seed("--seed", args.seed)
    run_demo(args.out, console=console, other=args.library, budget=args.budget, samples=args.samples,
             seed=args.seed)
    return 0


def explore(args: argparse.Namespace, console: Console) -> int:
    """``eulerlab explore --seq SEQ --middle ANGLE``."""
    from ..fitting import swing_plot

    if args.plot is not None:
        require("plots", "--plot (the swing figure)")
    plot = args.plot or (EXPLORE_PLOT if available("plots") else None)
    check_outputs({"--plot": plot})
    conv = convention(args.seq)
    if conv.n_axes != 3:
        raise ValueError(f"explore needs a three-axis sequence (e.g. 'ZYX', 'ZXZ'), got {conv.seq!r}")
    given = [args.middle] if args.angles is None else _three_angles(args.angles)
    option = "--middle" if args.angles is None else "--angles"
    turn = 360.0 if args.degrees else 2 * math.pi
    for value in given:
        if not (math.isfinite(value) and abs(value) <= turn):
            unit = "degrees" if args.degrees else "radians"
            what = "be a finite angle" if args.angles is None else "hold finite angles"
            raise ValueError(f"{option} must {what} within one turn, [-{turn:.6g}, {turn:.6g}] {unit}, "
                             f"got {value!r}" + ("; for degrees add --degrees" if not args.degrees and
                                                 abs(value) <= 360 else ""))
    chosen = [math.radians(v) for v in given] if args.degrees else given
    a = np.array([0.4, chosen[0], -0.7] if args.angles is None else chosen)
    r = compose(a, conv)
    d = float(ambiguity.lock_distance_matrix(r, conv))
    shown = ", ".join(map(str, given))  # as given: every digit
    console.print(f"{conv}: {'middle angle' if args.angles is None else 'angles'} {shown} "
                  f"({'deg' if args.degrees else 'rad'}), {math.degrees(d):.4g} deg from the lock")
    both = ambiguity.equivalent(decompose(r, conv), conv)
    for label, t in zip(("canonical", "other member"), both, strict=True):
        console.print(f"  {label:13s} {np.round(np.degrees(t), 6).tolist()} deg")
    kappa = int(ambiguity.identifiable_sign(both[0][1], conv))
    name = "a1 + a3" if kappa > 0 else "a1 - a3"
    console.print(f"identifiable near this lock: {name} = {math.degrees(both[0][0] + kappa * both[0][2]):.6g} deg; "
                  "the other combination is free at the lock")
    # a short geodesic through the rotation, crossing the locked set
    axis = np.cross(r[:, conv.intrinsic_axes[0]], np.array([1.0, 0.3, 0.2]))
    axis /= np.linalg.norm(axis)
    t = np.linspace(-2 * max(d, 1e-3), 2 * max(d, 1e-3), 401)
    path = r @ so3.exp(t[:, None] * axis)
    angles = ambiguity.unwrap(decompose(path, conv), conv)
    swing = np.max(np.abs(np.diff(angles, axis=0)), axis=0)
    console.print(f"along a {math.degrees(t[-1] - t[0]):.3g} deg geodesic past the lock the outer angles move by "
                  f"{math.degrees(np.ptp(angles[:, 0])):.3g} and {math.degrees(np.ptp(angles[:, 2])):.3g} deg "
                  f"(largest step {math.degrees(float(swing[[0, 2]].max())):.3g} deg per "
                  f"{math.degrees(t[1] - t[0]):.2g} deg of rotation)")
    if plot is None:
        say(console, f"no figure ({EXPLORE_PLOT}): matplotlib is not installed; pip install 'eulerlab[plots]'",
            style="yellow")
        return 0
    out = swing_plot(t, angles, conv.seq, plot, f"{conv.seq}: {math.degrees(d):.3g} deg from the lock")
    wrote(console, out)
    return 0


def _three_angles(text: str) -> list[float]:
    """``A1,A2,A3`` as three numbers (ValueError naming the text otherwise)."""
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        values = []
    if len(values) != 3:
        raise ValueError(f"--angles takes three comma-separated numbers, e.g. 0.4,1.5,-0.7; got {text!r}")
    return values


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
