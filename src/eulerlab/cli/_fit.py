"""``eulerlab fit`` and ``eulerlab posterior``: angles from measured matrices."""

from __future__ import annotations

import argparse
import json
import math
from collections.abc import Callable

import numpy as np
from rich.console import Console

from .._progress import progress_bar
from ..conventions import convention

Command = Callable[[str, str], argparse.ArgumentParser]

#: Rows fitted per progress step (a multiple of the fit's size classes: compiled once).
CHUNK = 4096


def add_commands(command: Command) -> None:
    """Declare the commands of this module on the parser."""
    p = command("fit", "fit Euler angles to measured matrices (.npy, .csv, .json) with standard errors")
    p.add_argument("file", help="matrices: .npy (n, 3, 3), CSV (9 columns row-major, optional timestamp first), JSON")
    p.add_argument("--seq", required=True, help="the convention of the angles (e.g. ZYX, xyz, XZ)")
    p.add_argument("--sigma", type=float, help="entry noise (default: estimated per matrix from the residual)")
    p.add_argument("--degrees", action="store_true", help="print degrees")
    p.add_argument("--json", metavar="PATH", help="write the results as JSON")
    p.set_defaults(func=fit)
    p = command("posterior", "sample the posterior of the angles of one measured matrix (emcee)")
    p.add_argument("file", help="matrices (.npy, .csv, .json); --row picks one")
    p.add_argument("--seq", required=True, help="a three-axis sequence")
    p.add_argument("--sigma", type=float, required=True, help="entry noise")
    p.add_argument("--row", type=int, default=0, help="which matrix of the file (default 0)")
    p.add_argument("--samples", type=int, default=20_000, help="posterior samples (default 20000)")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("--plot", metavar="PATH", help="write the corner plot (PNG)")
    p.add_argument("--json", metavar="PATH", help="write the summary as JSON")
    p.set_defaults(func=posterior)


def fit(args: argparse.Namespace, console: Console) -> int:
    """``eulerlab fit FILE --seq SEQ``: a table of angles +- standard errors per row."""
    from rich.table import Table

    from ..fitting import fit as run_fit
    from ..fitting.io import read_matrices
    from ..fitting.least_squares import FitResult, concatenate

    seq = convention(args.seq).seq  # a bad sequence is reported before any work starts
    matrices, stamps = read_matrices(args.file)
    parts: list[FitResult] = []
    with progress_bar(console) as bar:
        task = bar.add_task(f"fitting {len(matrices)} matrices", total=len(matrices))
        for start in range(0, len(matrices), CHUNK):
            chunk = matrices[start : start + CHUNK]
            parts.append(run_fit(chunk, seq, sigma=args.sigma))
            bar.update(task, advance=len(chunk))
    res = concatenate(parts)
    unit = "deg" if args.degrees else "rad"
    scale = 180 / math.pi if args.degrees else 1.0
    k = res.angles.shape[1]
    table = Table(title=f"eulerlab fit {args.file} --seq {res.seq} ({unit}, +- one standard error)")
    for col in ("row", *(["t"] if stamps is not None else []), "status", *(f"a{j + 1}" for j in range(k)),
                "residual", "lock"):
        table.add_column(col, justify="right" if col.startswith("a") else "left")
    rows = []
    for i in range(len(matrices)):
        ok = res.status[i] == "ok"
        angles = [f"{a * scale:+.4f} +- {e * scale:.2g}" if ok else "" for a, e in zip(res.angles[i], res.stderr[i])]
        near = ok and res.kappa.size and res.locked[i]
        lock = f"near lock: {res.identifiable(i, degrees=args.degrees)}" if near else ""
        table.add_row(str(i), *([f"{stamps[i]:g}"] if stamps is not None else []), str(res.status[i]),
                      *angles, f"{res.residual[i]:.2g}" if ok else "", lock)
        rows.append({"row": i, "status": str(res.status[i]),
                     "angles": [float(a) * scale for a in res.angles[i]] if ok else None,
                     "stderr": [float(e) * scale for e in res.stderr[i]] if ok else None,
                     "residual": float(res.residual[i]) if ok else None, "locked": bool(res.locked[i]),
                     "converged": bool(res.converged[i])})
    console.print(table)
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"file": args.file, "seq": res.seq, "unit": unit, "sigma": args.sigma,
                       "rows": rows}, fh, indent=1, default=lambda x: None if np.isnan(x) else x)
        console.print(f"wrote {args.json}")
    return 0


def posterior(args: argparse.Namespace, console: Console) -> int:
    """``eulerlab posterior FILE --seq SEQ --sigma S``: the posterior summary of one matrix."""
    from ..fitting import posterior as sample
    from ..fitting.io import read_matrices
    from ..fitting.plots import corner_plot

    if convention(args.seq).n_axes != 3:
        raise ValueError(f"posterior needs a three-axis sequence (e.g. 'ZYX', 'ZXZ'), got {args.seq!r}")
    matrices, _ = read_matrices(args.file)
    if not 0 <= args.row < len(matrices):
        raise ValueError(f"--row {args.row} is out of range: {args.file} holds {len(matrices)} matrices")
    with progress_bar(console) as bar:
        task = bar.add_task(f"sampling {args.samples} draws (emcee steps)", total=None)
        post = sample(matrices[args.row], args.seq, sigma=args.sigma, n_samples=args.samples, seed=args.seed,
                      progress=lambda done, total: bar.update(task, completed=done, total=total))
    s = post.summary()
    deg = 180 / math.pi
    for k, a in enumerate(s["angles"]):
        console.print(f"a{k + 1} = {a['mean'] * deg:+.4f} deg, sd {a['sd'] * deg:.3g}, 95% "
                      f"[{a['interval'][0] * deg:+.4f}, {a['interval'][1] * deg:+.4f}], ESS {a['ess']:.0f}")
    ident = s["identifiable"]
    console.print(f"identifiable {ident['combination']} = {ident['mean'] * deg:+.4f} deg, sd {ident['sd'] * deg:.3g}, "
                  f"ESS {ident['ess']:.0f}; ridge (a1, a3) direction {s['ridge']['direction (a1, a3)']}, "
                  f"acceptance {post.acceptance:.2f}")
    if args.plot:
        corner_plot(post, args.plot)
        console.print(f"wrote {args.plot}")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(s, fh, indent=1)
        console.print(f"wrote {args.json}")
    return 0
