"""``eulerlab identify``: name the convention of a log of rotations paired with angles.

The files go through the readers of ``eulerlab fit`` (:mod:`eulerlab.io._readers`), so a bad file
gets the same one-line error naming the file, the line and the column. Exit status: 0 when some
candidate fits every row, 1 when none does (a log that mixes conventions or has glitches or bad
rows), 2 for usage errors (bad files, different row counts).
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from rich.console import Console

from .. import _args
from .._identification import Identification
from .._identification import identify as identify_log
from ..io import check_outputs, say, write_json, wrote
from ._logs import add_log_options, read_log

Command = Callable[[str, str], argparse.ArgumentParser]

#: Twin pairs of candidates printed by default (``--show``); --json always gets all of them.
SHOW = 10
#: Header names of a leading index or time column of the angle file (compared lower-case).
TIME_NAMES = frozenset({"t", "time", "timestamp", "timestamps", "stamp", "index", "idx", "i", "n", "row", "sample",
                        "frame", "id", "#", "sec", "seconds", "s", "ms", "us", "ns"})

_ANGLE_WIDTHS = "expected 1 to 3 angles, optionally after an index or time column"


def add_commands(command: Command) -> None:
    """Declare the commands of this module on the parser."""
    p = command("identify", "name every convention that links logged rotations to logged angles")
    rot = p.add_mutually_exclusive_group(required=True)
    rot.add_argument("--matrices", metavar="FILE",
                     help="rotation matrices: .npy (n, 3, 3), CSV (9 columns row-major, optional time first), JSON")
    rot.add_argument("--quaternions", metavar="FILE",
                     help="quaternions, wxyz or xyzw (both are tried): .npy (n, 4), CSV (4 columns, optional time "
                          "first), JSON")
    add_log_options(rot.add_argument, p.add_argument)
    p.add_argument("--angles", metavar="FILE", required=True,
                   help="the angles, one row per rotation: 1 to 3 columns, optionally after an index or time column "
                        "(4 columns, a header naming it, e.g. 't' or 'time', or equal to the rotation file's time "
                        "column)")
    p.add_argument("--angle-columns", type=int, choices=(1, 2, 3), metavar="N",
                   help="the angles are the last N columns of the angle file (default: all, or all but a leading "
                        "index/time column)")
    p.add_argument("--tol", type=float,
                   help="the largest rotation angle (rad) between a row and a candidate that still fits, and the "
                        "orthonormality limit of the matrices (default: inferred from the files' precision, the "
                        "digits written, float32, the matrices' orthonormality; at least 1e-6)")
    p.add_argument("--show", type=int, default=SHOW, metavar="N",
                   help=f"candidates (twin pairs) to print (default {SHOW}); --json gets them all")
    p.add_argument("--json", metavar="PATH", help="write every candidate and the row ranges as strict JSON")
    p.set_defaults(func=identify)


def _rotations(args: argparse.Namespace) -> tuple[np.ndarray, np.ndarray | None, str, str]:
    """(matrices (n, 3, 3) or quaternions (n, 4), the file's time column or None, what was read, noun)."""
    from ..io import MatrixReader, read_quaternions

    if args.topic is not None and args.ulog is None and args.rosbag is None:
        raise ValueError("--topic names the topic of --ulog FILE or --rosbag PATH; there is none")
    if args.matrices is not None:
        reader = MatrixReader(args.matrices)
        mats, stamps = reader.read()
        return mats, stamps, reader.describe(), "matrices"
    if args.ulog is not None or args.rosbag is not None:
        quats = read_log(args)
    else:
        quats = read_quaternions(args.quaternions)
    return quats.quaternions, quats.timestamps, quats.describe(), "quaternions"


def _angles(args: argparse.Namespace, stamps: np.ndarray | None) -> tuple[np.ndarray, np.ndarray | None, str]:
    """(angles (n, k), the leading index/time column or None, what was read): the columns are all
    angles unless ``--angle-columns`` says fewer, there are 4, the header names the first one as
    an index or time, or the first one equals the rotation file's time column."""
    from ..io import read_table

    table = read_table(args.angles, widths=(1, 2, 3, 4), name="angles", expected=_ANGLE_WIDTHS)
    v = table.values
    w = v.shape[1]
    why = ""
    if args.angle_columns is not None:
        k = args.angle_columns
        if w not in (k, k + 1):
            raise ValueError(f"{table.path}: {w} columns, but --angle-columns {k} expects {k} (or {k + 1} with an "
                             "index or time column first)")
        why = "--angle-columns"
    elif w == 4:
        k, why = 3, "4 columns"
    elif w > 1 and table.header and table.header[0].lower() in TIME_NAMES:
        k, why = w - 1, f"the header calls it {table.header[0]!r}"
    elif w > 1 and stamps is not None and len(stamps) == len(v) and np.array_equal(v[:, 0], stamps):
        k, why = w - 1, "it equals the rotation file's time column"
    else:
        k = w
    text = table.describe("angle rows")
    if k < w:
        text += f"; the first column is an index or time ({why}), the angles are the other {k}"
    lead = v[:, 0] if k < w else table.timestamps
    return v[:, w - k:], lead, text


def identify(args: argparse.Namespace, console: Console) -> int:
    """``eulerlab identify``: the candidates, the rows each fits, the rows none fits."""
    tol = None if args.tol is None else _args.tolerance("--tol", args.tol, zero=False)
    if args.show < 0:
        raise ValueError(f"--show must be a number of candidates >= 0, got {args.show}")
    rot_option, rot_file = next((f"--{name}", getattr(args, name)) for name in ("matrices", "quaternions", "ulog",
                                                                                 "rosbag")
                                if getattr(args, name) is not None)
    if Path(rot_file).resolve() == Path(args.angles).resolve():
        raise ValueError(f"{rot_option} and --angles are the same file {str(args.angles)!r}; expected two files")
    check_outputs({"--json": args.json}, inputs={rot_option: rot_file, "--angles": args.angles})
    rotations, stamps, rot_text, noun = _rotations(args)
    angles, lead, angle_text = _angles(args, stamps)
    if len(rotations) != len(angles):
        raise ValueError(f"{rot_file} has {len(rotations)} rows of {noun} but {args.angles} has {len(angles)} rows "
                         "of angles; expected one angle row per rotation")
    result = identify_log(angles, **{noun: rotations}, tol=tol)
    say(console, rot_text)
    say(console, angle_text)
    mismatch = _time_mismatch(stamps, lead)
    if mismatch:
        say(console, f"note: {mismatch}", style="yellow")
    for i, line in enumerate(result.summary()):
        say(console, line, style="bold" if i == 0 else None)
    _print_candidates(console, result, args.show)
    for note in result.notes:
        say(console, f"note: {note}", style="yellow")
    few = not result.candidates or result.candidates[0].n_fitted < result.n_rows / 2
    if few and angles.shape[1] > 1 and lead is None:  # the first column may be a time column
        say(console, f"hint: if the first column of {args.angles} is an index or time, pass --angle-columns "
                     f"{angles.shape[1] - 1}")
    if args.json:
        data: dict[str, Any] = {rot_option[2:]: str(rot_file), "angles": str(args.angles),
                                "angle_columns": int(angles.shape[1]), "time_column": lead is not None}
        wrote(console, write_json(args.json, {**data, **result.to_json()}))
    return 0 if result.fits_all else 1


def _time_mismatch(stamps: np.ndarray | None, lead: np.ndarray | None) -> str:
    """A note when both files have a leading index/time column and they differ."""
    if stamps is None or lead is None or len(stamps) != len(lead):
        return ""
    differ = np.flatnonzero(~((stamps == lead) | (np.isnan(stamps) & np.isnan(lead))))
    if not len(differ):
        return ""
    i = int(differ[0])
    return (f"the files' time columns differ on {len(differ)} rows (first: row {i}, {stamps[i]:g} vs {lead[i]:g}); "
            "the rows are paired by position")


def _print_candidates(console: Console, result: Identification, show: int) -> None:
    """Each twin pair once (its first spelling names the other), the first ``show`` of them."""
    if not result.candidates:
        return
    pairs = []
    seen: set[tuple[Any, ...]] = set()
    for c in result.candidates:
        key = (c.seq, c.order, c.unit, c.transposed, c.layout)
        if key in seen:
            continue
        seen.add((*c.twin, c.unit, c.transposed, c.layout))
        pairs.append(c)
    complete = [c for c in pairs if c.fits_all]
    title = "candidates that fit every row:" if complete else "candidates that fit the most rows:"
    shown = (complete or pairs)[:show]
    if shown:
        say(console, title)
    for c in shown:
        say(console, f"  {c.describe()}")
    rest = len(complete or pairs) - len(shown)
    if rest > 0:
        say(console, f"  ... and {rest} more (all of them in --json)")
