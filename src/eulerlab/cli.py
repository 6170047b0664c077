"""The ``eulerlab`` command line: ``check``, ``conventions`` and ``demo``."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from rich.console import Console

from . import __version__

__all__ = ["main"]


def _cmd_conventions(args: argparse.Namespace, console: Console) -> int:
    from ._tour import conventions_table

    console.print(conventions_table(args.seq))
    return 0


def _cmd_check(args: argparse.Namespace, console: Console) -> int:
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    from .properties import CheckOptions, check, load_target
    from .properties.catalogue import PROPERTIES
    from .properties.fixed import FIXED_PROPERTIES
    from .properties.report import render, to_markdown
    from .properties.runner import default_seqs

    target = load_target(args.target, seq=args.seq)
    if args.degrees:
        target.degrees = True
    seqs = default_seqs(target)
    steps = len(seqs) * (len(PROPERTIES) + len(FIXED_PROPERTIES) + 1)
    options = CheckOptions(budget=args.budget) if args.budget is not None else CheckOptions()
    with Progress(TextColumn("{task.description:<40}"), BarColumn(), TextColumn("{task.completed}/{task.total}"),
                  TimeElapsedColumn(), console=console, transient=True) as bar:
        task = bar.add_task("checking", total=steps)
        report = check(target, seqs, options, progress=lambda d: bar.update(task, advance=1, description=d))
    render(report, console)
    if args.json:
        report.write_json(args.json)
        console.print(f"wrote {args.json}")
    if args.markdown:
        with open(args.markdown, "w") as fh:
            fh.write(to_markdown(report))
        console.print(f"wrote {args.markdown}")
    return report.exit_code


def _cmd_adapters(args: argparse.Namespace, console: Console) -> int:
    from rich.table import Table

    from . import adapters
    from .adapters import native

    if args.action == "build":
        names = list(native.NATIVE) if args.names == ["all"] or not args.names else args.names
        failed = 0
        for name in names:
            if name not in native.NATIVE:
                raise ValueError(f"unknown native adapter {name!r}; expected one of {', '.join(native.NATIVE)} or all")
            with console.status(f"building {name} ..."):
                try:
                    path = native.build(name)
                except RuntimeError as exc:  # go on with the others; report at the end
                    console.print(f"[red]{exc}[/]", highlight=False)
                    failed += 1
                    continue
            console.print(f"{name}: built in {path}")
        return 1 if failed else 0
    table = Table(title="eulerlab adapters")
    for col in ("name", "language", "conventions", "status"):
        table.add_column(col)
    for name in adapters.names():
        if name in native.NATIVE:
            a = native.NATIVE[name]
            table.add_row(name, a.language, str(len(a.conventions)), native.status(name))
            continue
        try:
            obj = adapters.load(name)
            state = "available"
        except adapters.MissingLibrary as exc:
            obj, state = None, f"unavailable: {exc}"
        count = str(len(obj.conventions)) if obj is not None else "?"
        table.add_row(name, "python", count, state)
    console.print(table)
    return 0


def _cmd_matrix(args: argparse.Namespace, console: Console) -> int:
    from rich.progress import Progress

    from . import adapters
    from .properties.matrix import run_matrix

    names = args.only or [n for n in adapters.names() if n != "eulerlab"]
    with Progress(console=console, transient=True) as bar:
        task = bar.add_task("matrix", total=None)
        m = run_matrix(names, progress=lambda d: bar.update(task, description=d))
    text = m.to_markdown()
    console.print(text.split("## Failures")[0], highlight=False)
    if args.markdown:
        with open(args.markdown, "w") as fh:
            fh.write(text)
        console.print(f"wrote {args.markdown}")
    if args.json:
        m.write_json(args.json)
        console.print(f"wrote {args.json}")
    return 0


def _cmd_fit(args: argparse.Namespace, console: Console) -> int:
    import json
    import math

    import numpy as np
    from rich.table import Table

    from .fitting import fit
    from .fitting.io import read_matrices

    matrices, stamps = read_matrices(args.file)
    with console.status(f"fitting {len(matrices)} matrices ..."):
        res = fit(matrices, args.seq, sigma=args.sigma)
    unit = "deg" if args.degrees else "rad"
    scale = 180 / math.pi if args.degrees else 1.0
    table = Table(title=f"eulerlab fit {args.file} --seq {res.seq} ({unit})")
    for col in ("row", *(["t"] if stamps is not None else []), "status", "angles +- stderr", "residual", "lock"):
        table.add_column(col)
    rows = []
    for i in range(len(matrices)):
        ok = res.status[i] == "ok"
        angles = " ".join(f"{a * scale:+.4f}+-{e * scale:.2g}" for a, e in zip(res.angles[i], res.stderr[i]))
        lock = ""
        if ok and res.kappa.size and res.locked[i]:
            lock = f"near lock: {res.identifiable(i)}"
        table.add_row(str(i), *([f"{stamps[i]:g}"] if stamps is not None else []), str(res.status[i]),
                      angles if ok else "", f"{res.residual[i]:.2g}" if ok else "", lock)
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


def _cmd_posterior(args: argparse.Namespace, console: Console) -> int:
    import json
    import math

    from .fitting import posterior
    from .fitting.io import read_matrices
    from .fitting.plots import corner_plot

    matrices, _ = read_matrices(args.file)
    if not 0 <= args.row < len(matrices):
        raise ValueError(f"--row {args.row} is out of range: {args.file} holds {len(matrices)} matrices")
    with console.status("sampling ..."):
        post = posterior(matrices[args.row], args.seq, sigma=args.sigma, n_samples=args.samples, seed=args.seed)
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


def _cmd_explore(args: argparse.Namespace, console: Console) -> int:
    import math

    import numpy as np

    from . import ambiguity, compose, decompose, so3
    from .conventions import convention
    from .fitting.plots import swing_plot

    conv = convention(args.seq)
    if conv.n_axes != 3:
        raise ValueError(f"explore needs a three-axis sequence, got {conv.seq!r}")
    middle = math.radians(args.middle) if args.degrees else args.middle
    a = np.array([0.4, middle, -0.7])
    r = compose(a, conv)
    d = float(ambiguity.lock_distance_matrix(r, conv))
    console.print(f"{conv}: middle angle {args.middle} ({'deg' if args.degrees else 'rad'}), "
                  f"{math.degrees(d):.4g} deg from the lock")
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
    out = swing_plot(t, angles, conv.seq, args.plot, f"{conv.seq}: {math.degrees(d):.3g} deg from the lock")
    console.print(f"wrote {out}")
    return 0


def _cmd_demo(args: argparse.Namespace, console: Console) -> int:
    from ._tour import run_tour

    run_tour(console)
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser (also used to render ``--help``)."""
    parser = argparse.ArgumentParser(
        prog="eulerlab",
        description="Property-based verification and fitting toolkit for Euler angles.",
    )
    parser.add_argument("--version", action="version", version=f"eulerlab {__version__}")
    parser.add_argument("--debug", action="store_true", help="show tracebacks for errors")
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--debug", action="store_true", default=argparse.SUPPRESS, help="show tracebacks for errors")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    def command(name: str, text: str) -> argparse.ArgumentParser:  # every command also takes --debug
        return sub.add_parser(name, help=text, parents=[common])

    p = command("check", "run the property catalogue on an Euler implementation")
    p.add_argument("target", help="a Python file, module, module:attr, or adapter name (eulerlab, scipy, ...)")
    p.add_argument("--seq", help="the convention to check (default: the declared one, or all an adapter offers)")
    p.add_argument("--degrees", action="store_true", help="the implementation takes and returns degrees")
    p.add_argument("--budget", type=float, help="seconds per convention for scalar implementations (default 12)")
    p.add_argument("--json", metavar="PATH", help="write the results as JSON")
    p.add_argument("--markdown", metavar="PATH", help="write the results as a Markdown table")
    p.set_defaults(func=_cmd_check)
    p = command("fit", "fit Euler angles to measured matrices (.npy, .csv, .json) with standard errors")
    p.add_argument("file", help="matrices: .npy (n, 3, 3), CSV (9 columns row-major, optional timestamp first), JSON")
    p.add_argument("--seq", required=True, help="the convention of the angles (e.g. ZYX, xyz, XZ)")
    p.add_argument("--sigma", type=float, help="entry noise (default: estimated per matrix from the residual)")
    p.add_argument("--degrees", action="store_true", help="print degrees")
    p.add_argument("--json", metavar="PATH", help="write the results as JSON")
    p.set_defaults(func=_cmd_fit)
    p = command("posterior", "sample the posterior of the angles of one measured matrix (emcee)")
    p.add_argument("file", help="matrices (.npy, .csv, .json); --row picks one")
    p.add_argument("--seq", required=True, help="a three-axis sequence")
    p.add_argument("--sigma", type=float, required=True, help="entry noise")
    p.add_argument("--row", type=int, default=0, help="which matrix of the file (default 0)")
    p.add_argument("--samples", type=int, default=20_000, help="posterior samples (default 20000)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--plot", metavar="PATH", help="write the corner plot (PNG)")
    p.add_argument("--json", metavar="PATH", help="write the summary as JSON")
    p.set_defaults(func=_cmd_posterior)
    p = command("explore", "the non-uniqueness class and the swing of the angles at a distance from the lock")
    p.add_argument("--seq", required=True, help="a three-axis sequence")
    p.add_argument("--middle", type=float, required=True, help="the middle angle (radians unless --degrees)")
    p.add_argument("--degrees", action="store_true")
    p.add_argument("--plot", metavar="PATH", default="explore.png", help="the figure (default explore.png)")
    p.set_defaults(func=_cmd_explore)
    p = command("adapters", "list the built-in adapters (`list`) or build the native ones (`build`)")
    p.add_argument("action", choices=["list", "build"], nargs="?", default="list")
    p.add_argument("names", nargs="*", help="native adapters to build (default: all)")
    p.set_defaults(func=_cmd_adapters)
    p = command("matrix", "run the suites over every available adapter: the conformance matrix")
    p.add_argument("--json", metavar="PATH", help="write all reports as JSON")
    p.add_argument("--markdown", metavar="PATH", help="write the matrix and the counterexamples as Markdown")
    p.add_argument("--only", nargs="*", metavar="NAME", help="only these adapters")
    p.set_defaults(func=_cmd_matrix)
    p = command("conventions", "list Euler conventions: kind, lock, ranges, counterpart")
    p.add_argument("seq", nargs="*", help="sequences or presets to show (default: all 24 and the presets)")
    p.set_defaults(func=_cmd_conventions)
    p = command("demo", "a short tour of the core: conventions, a lock case, the notes' examples")
    p.set_defaults(func=_cmd_demo)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns the exit status (0 success, 1 a property failed, 2 usage error)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    console = Console()
    try:
        return int(args.func(args, console))
    except ValueError as exc:  # user errors: one clear line, no traceback
        if args.debug:
            raise
        console.print(f"[bold red]error:[/] {exc}", highlight=False)
        return 2


if __name__ == "__main__":
    sys.exit(main())
