"""``eulerlab fit`` and ``eulerlab posterior``: angles from measured matrices.

``fit`` streams source -> fit -> sinks, the same way for every input: it reads the file in chunks of
:data:`CHUNK` rows (a :class:`~eulerlab.io.Source`: matrices, quaternions, vector observations, or a
lazy input that dask fits chunk by chunk), the next chunk in a background thread while the current
one is fitted (:class:`~eulerlab.io.Prefetch`), fits each chunk, hands its rows to the sinks at once
(``--json``: the rows as :meth:`~eulerlab.fitting.FitResult.json_bytes` writes them; ``--out``: the
columns of :meth:`~eulerlab.fitting.FitResult.columns`) and keeps only what the table and the summary
need (the first rows, the rows with the largest residuals, the first flagged rows, counts). Memory is
bounded by a few chunks, not by the file (CSV and .npy; JSON files are parsed whole). An error of the
reader reaches the command after the chunks before it, and nothing is left at the ``--json`` path.
"""

from __future__ import annotations

import argparse
import contextlib
import heapq
import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from rich.console import Console
from rich.text import Text

from .. import _args
from .._dask import iter_chunks, scheduler_client
from .._extras import require
from ..conventions import convention
from ..fitting import FitResult, corner_plot, fit_quaternions, fit_vectors
from ..fitting import fit as run_fit
from ..fitting import posterior as sample
from ..io import (
    LAZY_SUFFIXES,
    OUT_SUFFIXES,
    STDIN,
    STREAM_KINDS,
    Block,
    Chunk,
    JsonRows,
    MatrixReader,
    Prefetch,
    QuaternionChunk,
    QuaternionFile,
    QuaternionReader,
    ResultWriter,
    RowBlock,
    Sink,
    Source,
    VectorChunk,
    check_output,
    check_outputs,
    lazy_matrices,
    lazy_quaternions,
    lazy_vectors,
    read_vectors,
    say,
    write_json,
    wrote,
)
from ..targets import QUATERNION_LAYOUTS
from ._logs import add_log_options, read_log
from ._progress import progress_bar
from ._timings import Timings

Command = Callable[[str, str], argparse.ArgumentParser]

#: Rows read and fitted at a time (the iterative solver runs on blocks of its own, whatever the chunk's
#: size, so nothing is padded or compiled again for the last, shorter chunk)
CHUNK = 16384
#: Blocks read ahead of the one being fitted (:class:`~eulerlab.io.Prefetch`): memory holds this many more
PREFETCH = 1
#: ``--table auto``: every row up to this many rows ...
TABLE_ALL_UP_TO = 200
#: ... and past that the first, the worst and the first flagged rows, this many of each.
TABLE_KEEP = 20
#: Row numbers listed per reason in the summary.
SUMMARY_ROWS = 5

_TABLE_HELP = ("which rows to show: 'auto' (default: every row up to 200 rows; past that the first 20, the 20 "
               "with the largest residuals and the first 20 flagged, then a summary), N (the first N, the N worst "
               "and the first N flagged), 'all' (every row, printed as plain text while fitting) or 'none' "
               "(the summary only). --json always gets every row")


_FORMAT_HELP = ("the format of FILE (or --quaternions FILE) when it is - (standard input), which is never guessed: "
                "csv or json")


def add_commands(command: Command) -> None:
    """Declare the commands of this module on the parser."""
    p = command("fit", "fit Euler angles, with standard errors, to measured matrices, --vectors or --quaternions")
    p.add_argument("file", nargs="?",
                   help="matrices: .npy (n, 3, 3), CSV (9 columns row-major, optional timestamp first), JSON; "
                        "- reads standard input (with --format)")
    p.add_argument("--format", choices=STREAM_KINDS, help=_FORMAT_HELP)
    p.add_argument("--vectors", metavar="FILE",
                   help="fit vector observations instead (Wahba's problem): CSV or .npy rows of 6 numbers per "
                        "direction (body x y z, reference x y z), optional timestamp first; .npy (n, k, 2, 3); "
                        'JSON {"body": (n, k, 3), "reference": ..., "weights": ..., "timestamps": ...}')
    p.add_argument("--quaternions", metavar="FILE",
                   help="fit measured quaternions instead (with --layout): CSV (4 columns, optional timestamp "
                        'first), .npy (n, 4) or (n, 5), JSON [[q1, q2, q3, q4], ...] or {"quaternions": ..., '
                        '"timestamps": ...}, Zarr (n, 4) or a group of quaternions and timestamps, Parquet (4 or 5 '
                        "columns)")
    p.add_argument("--layout", choices=QUATERNION_LAYOUTS,
                   help="--quaternions: the order of the components (w first or last); required, never guessed")
    add_log_options(p.add_argument, p.add_argument)
    p.add_argument("--seq", required=True, help="the convention of the angles (e.g. ZYX, xyz, XZ)")
    p.add_argument("--sigma", type=float,
                   help="entry noise of matrices, direction noise (rad) of vectors, or component noise of quaternions "
                        "(default: estimated per row; for quaternions from their norms)")
    p.add_argument("--weights", type=_weights_option, metavar="W1,W2,...",
                   help="--vectors: relative weight of each direction (e.g. 1,0.0625), the same for every row")
    p.add_argument("--loss", choices=("l2", "huber", "cauchy"), default="l2",
                   help="least squares (default) or a robust loss (outlying entries or directions count less)")
    p.add_argument("--scale", type=float, help="the robust loss's scale (default: 1.345 or 2.385 sigma)")
    p.add_argument("-o", "--out", metavar="PATH",
                   help="write every row's results to a Zarr store (.zarr) or a Parquet file (.parquet), chunk by "
                        "chunk (the dask extra)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="fit on a running dask.distributed scheduler (e.g. tcp://host:8786); Zarr and Parquet "
                        "inputs are fitted chunk by chunk with dask's threads without it")
    p.add_argument("--degrees", action="store_true", help="print degrees")
    p.add_argument("--json", metavar="PATH", help="write every row as JSON (strict: null, never NaN)")
    p.add_argument("--table", type=_table_option, default="auto", metavar="{auto,all,none,N}", help=_TABLE_HELP)
    p.add_argument("--profile", action="store_true",
                   help="print where the time went: start and import, read, fit, write, table (seconds)")
    p.set_defaults(func=fit)
    p = command("posterior", "sample the posterior of the angles of one measured matrix (emcee)")
    p.add_argument("file", help="matrices (.npy, .csv, .json; - reads standard input, with --format); --row picks one")
    p.add_argument("--format", choices=STREAM_KINDS, help=_FORMAT_HELP)
    p.add_argument("--seq", required=True, help="a three-axis sequence")
    p.add_argument("--sigma", type=float, required=True, help="entry noise")
    p.add_argument("--row", type=int, default=0, help="which matrix of the file (default 0)")
    p.add_argument("--samples", type=int, default=20_000, help="the least posterior samples (default 20000)")
    p.add_argument("--target-ess", type=float, default=2000.0,
                   help="sample in rounds until every angle and the combination reach this ESS (default 2000)")
    p.add_argument("--max-seconds", type=float, default=60.0, help="time limit of the rounds (default 60)")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("--plot", metavar="PATH", help="write the corner plot (PNG)")
    p.add_argument("--json", metavar="PATH", help="write the summary as JSON")
    p.set_defaults(func=posterior)


def _table_option(text: str) -> str | int:
    """``--table``: 'auto', 'all', 'none' or a non-negative integer."""
    if text in ("auto", "all", "none"):
        return text
    try:
        n = int(text)
    except ValueError:
        n = -1
    if n < 0:
        raise argparse.ArgumentTypeError(f"expected auto, all, none or a row count, got {text!r}")
    return n


def _weights_option(text: str) -> list[float]:
    """``--weights``: comma-separated finite numbers >= 0."""
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        values = []
    if not values or not all(math.isfinite(v) and v >= 0 for v in values):
        raise argparse.ArgumentTypeError(f"expected comma-separated weights >= 0 (e.g. 1,0.0625), got {text!r}")
    return values


def _check_sigma(sigma: float | None) -> None:
    if sigma is not None:
        _args.noise("--sigma", sigma)


# ------------------------------------------------------------------------------------------ fit
class _Rows:
    """What the table and the summary keep of a streamed fit: counts, the first rows, the rows with
    the largest residuals and the first flagged rows (display cells only), never the whole file."""

    def __init__(self, first: int, keep: int, scale: float, degrees: bool):
        self.first_limit, self.keep, self.scale, self.degrees = first, keep, scale, degrees
        self.n = self.ok = self.flagged_count = self.locked = self.unconverged = 0
        self.reasons: dict[str, list[Any]] = {}  # reason -> [count, first row numbers]
        self.unconverged_rows: list[int] = []
        self.first: dict[int, list[str]] = {}
        self.flagged: dict[int, list[str]] = {}
        self.worst: list[tuple[float, int, list[str]]] = []  # a min-heap of (residual, row, cells)
        self.residual_sum = 0.0
        self.residual_max = (-math.inf, -1)
        self.has_t = False

    def cells(self, res: FitResult, j: int, row: int, stamps: np.ndarray | None) -> list[str]:
        """The table's cells of row ``j`` of the chunk's fit ``res`` (file row ``row``)."""
        ok = bool(np.isfinite(res.residual[j]))  # fitted (an underdetermined vector set is fitted too)
        s = self.scale
        angles = [f"{a * s:+.4f} +- {e * s:.2g}" if ok else "" for a, e in zip(res.angles[j], res.stderr[j])]
        near = ok and res.kappa.size and res.locked[j]
        lock = f"near lock: {res.identifiable(j, degrees=self.degrees)}" if near else ""
        t = [f"{stamps[j]:g}"] if stamps is not None else []
        status = str(res.status[j]).split(":")[0]  # the details (a free axis) are in --json
        return [str(row), *t, status, *angles, f"{res.residual[j]:.2g}" if ok else "", lock]

    def add(self, res: FitResult, start: int, stamps: np.ndarray | None) -> None:
        """Count the chunk's fit ``res`` (rows ``start``...) and keep the rows the table may show."""
        k = len(res.status)
        self.has_t = stamps is not None
        ok = res.fitted()
        self.n += k
        self.ok += int(ok.sum())
        self.flagged_count += int((res.status != "ok").sum())
        self.locked += int((res.locked & ok).sum())
        bad = np.flatnonzero(ok & ~res.converged)
        self.unconverged += len(bad)
        self.unconverged_rows += [start + int(j) for j in bad[: SUMMARY_ROWS - len(self.unconverged_rows)]]
        for f in np.flatnonzero(res.status != "ok").tolist():
            # the reason without its details (an underdetermined row names its free axis after a colon)
            entry = self.reasons.setdefault(str(res.status[f]).split(":")[0], [0, []])
            entry[0] += 1
            if len(entry[1]) < SUMMARY_ROWS:
                entry[1].append(start + f)
            if len(self.flagged) < self.keep:
                self.flagged[start + f] = self.cells(res, f, start + f, stamps)
        for i in range(min(k, max(0, self.first_limit - start))):
            self.first[start + i] = self.cells(res, i, start + i, stamps)
        resid = np.where(ok, res.residual, -np.inf)
        if self.ok:
            self.residual_sum += float(np.sum(res.residual[ok]))
            big = int(np.argmax(resid))
            if resid[big] > self.residual_max[0]:
                self.residual_max = (float(resid[big]), start + big)
        if self.keep and ok.any():
            top = np.argsort(resid)[::-1][: self.keep]
            for j in top:
                if not ok[j]:
                    break
                item = (float(resid[j]), start + int(j), self.cells(res, int(j), start + int(j), stamps))
                if len(self.worst) < self.keep:
                    heapq.heappush(self.worst, item)
                elif item[0] > self.worst[0][0]:
                    heapq.heapreplace(self.worst, item)
                else:
                    break

    def json_summary(self) -> dict[str, object]:
        """The ``"summary"`` of the ``--json`` document: counts read, fitted, flagged (by reason),
        near the lock and not converged."""
        return {"read": self.n, "fitted": self.ok, "flagged": self.flagged_count,
                "reasons": {r: c for r, (c, _) in self.reasons.items()}, "near_lock": self.locked,
                "not_converged": self.unconverged}

    def summary(self, source: Source) -> list[str]:
        """The lines printed after the table: what was read, fitted, flagged and why."""
        lines = [source.describe()]
        text = f"fitted {self.ok}, flagged {self.flagged_count}"
        if self.reasons:
            text += ": " + "; ".join(f"{reason} {count} ({_rows(rows, count)})"
                                     for reason, (count, rows) in self.reasons.items())
        lines.append(text)
        if self.ok:
            mean = self.residual_sum / self.ok
            lines.append(f"residual: mean {mean:.2g}, max {self.residual_max[0]:.2g} (row {self.residual_max[1]}); "
                         f"{self.locked} near the lock; {self.unconverged} not converged"
                         + (f" ({_rows(self.unconverged_rows, self.unconverged)})" if self.unconverged else ""))
        return lines


def _rows(rows: list[int], count: int) -> str:
    text = ", ".join(map(str, rows))
    return f"row{'s' if count > 1 else ''} {text}{', ...' if count > len(rows) else ''}"


def _columns(k: int, has_t: bool) -> list[str]:
    return ["row", *(["t"] if has_t else []), "status", *(f"a{j + 1}" for j in range(k)), "residual", "lock"]


def fit(args: argparse.Namespace, console: Console) -> int:
    """``eulerlab fit FILE --seq SEQ``: a table of angles +- standard errors per row, a summary,
    and every row in ``--json``. Exit status 1 when a row was flagged (not fitted, or fitted with a
    free axis) or did not converge: every row is still written, as for a check's findings."""
    seq = convention(args.seq).seq  # a bad sequence, sigma or output is reported before any work starts
    _check_sigma(args.sigma)
    given = [name for name, value in (("FILE", args.file), ("--vectors", args.vectors),
                                      ("--quaternions", args.quaternions), ("--ulog", args.ulog),
                                      ("--rosbag", args.rosbag)) if value is not None]
    if len(given) != 1:
        raise ValueError("give one of FILE (measured matrices), --vectors FILE (vector observations), "
                         "--quaternions FILE (measured quaternions), --ulog FILE and --rosbag PATH (logs), "
                         + (f"not both {' and '.join(given)}" if given else "got neither"))
    logged = args.ulog is not None or args.rosbag is not None
    if args.quaternions is not None and args.layout is None:
        raise ValueError("--quaternions FILE needs --layout wxyz or xyzw (the order of its components: w first or "
                         "last; never guessed)")
    if args.layout is not None and args.quaternions is None:
        raise ValueError("--layout is the order of the components of --quaternions FILE; "
                         + ("a log's format fixes its own (ULog: w first; ROS: w last)" if logged else "there is none"))
    if args.topic is not None and not logged:
        raise ValueError("--topic names the topic of --ulog FILE or --rosbag PATH; there is none")
    quaternions = args.quaternions is not None or logged
    if quaternions and args.loss != "l2":
        raise ValueError(f"--loss {args.loss} is for matrices and vectors: a quaternion's own rotation is its fit")
    if args.weights is not None and args.vectors is None:
        raise ValueError("--weights weighs the directions of --vectors; matrices are weighted by --sigma")
    if args.scale is not None:
        _args.noise("--scale", args.scale)
    if args.vectors == "-":
        raise ValueError("--vectors - : vector observations are read from a file (CSV, .npy, JSON, Zarr, Parquet), "
                         "not from standard input; FILE - reads matrices")
    stdin = _stdin(args)
    path = _input_path(args)
    if args.out is not None and Path(args.out).suffix.lower() not in OUT_SUFFIXES:
        raise ValueError(f"--out {args.out!r}: expected a path ending in {' or '.join(OUT_SUFFIXES)}")
    # a Zarr store is a folder, which check_outputs refuses as a file path: the stores' own check
    # decides what --out may replace (nothing but an earlier result, never the input)
    folder_store = args.out is not None and Path(args.out).suffix.lower() == ".zarr" and Path(args.out).is_dir()
    check_outputs({"--json": args.json, "--out": None if folder_store else args.out},
                  inputs={"FILE": None if stdin else path})
    if args.out is not None:
        check_output(args.out, inputs=() if stdin else (path,))
    timings = Timings()
    k = convention(seq).n_axes
    source, fit_block = _open_source(args, seq, timings)
    unit = "deg" if args.degrees else "rad"
    scale = 180 / math.pi if args.degrees else 1.0
    mode = args.table
    keep = TABLE_KEEP if mode == "auto" else (mode if isinstance(mode, int) else 0)
    first = TABLE_ALL_UP_TO if mode == "auto" else keep
    rows = _Rows(first, keep, scale, args.degrees)
    plain = _PlainTable(console) if mode == "all" else None
    with contextlib.ExitStack() as stack:  # source -> fit -> sinks: --json, --out (and the table's rows)
        json_sink: JsonRows | None = None
        writer: ResultWriter | None = None
        sinks: list[Sink] = []
        if args.json:
            kind = "vectors" if args.vectors else "quaternions" if quaternions else "matrices"
            json_sink = JsonRows(args.json, FitResult.json_head(file=str(path), kind=kind, seq=seq, unit=unit,
                                                                sigma=args.sigma, loss=args.loss), scale=scale)
            stack.callback(json_sink.abort)  # a no-op once closed
            sinks.append(json_sink)
        # a file's next block is read in a thread while this one is fitted and written (closed before the
        # sinks are aborted after an error); a lazy input's blocks are computed by dask's own threads
        # already, and one more fitted block ahead would only hold memory
        blocks: Iterator[Block] = (iter(source) if isinstance(source, _LazySource)
                                      else stack.enter_context(Prefetch(source, depth=PREFETCH)))
        with progress_bar(console) as bar:
            task = bar.add_task(f"fitting {Path(path).name}", total=None)
            while True:
                with timings.phase("read"):
                    ch = next(blocks, None)
                if ch is None:
                    break
                n = ch.size
                with timings.phase("fit"):
                    res = fit_block(ch).head(n)
                    rows.add(res, ch.start, ch.timestamps)
                if args.out and writer is None:  # sized by the first block (a source that knows its rows)
                    total = source.row_count()
                    if total is None:
                        raise ValueError("--out needs the number of rows up front: use it with .npy, Zarr, Parquet "
                                         "or vector files (or --json for CSV and JSON matrices)")
                    writer = ResultWriter(args.out, total, k, ch.timestamps is not None, CHUNK, inputs=(path,))
                    stack.callback(writer.abort)  # a no-op once closed
                    sinks.append(writer)
                with timings.phase("write"):
                    for sink in sinks:
                        sink.write(res, ch)
                if plain is not None:
                    plain.print([rows.cells(res, j, ch.start + j, ch.timestamps) for j in range(n)],
                                _columns(k, ch.timestamps is not None))
                read = ch.start + n
                estimate = read if ch.done >= ch.total else max(read + 1, round(read * ch.total / max(ch.done, 1)))
                bar.update(task, completed=read, total=estimate)
        if isinstance(blocks, Prefetch):
            timings.beside("read", blocks.seconds)
        with timings.phase("write"):
            if json_sink is not None:
                json_sink.close(FitResult.json_tail(rows.json_summary()))
            if writer is not None:
                writer.close()
    with timings.phase("table"):
        if mode != "all" and mode != "none" and mode != 0:
            _print_table(console, args, rows, seq, unit, k)
        for line in rows.summary(source):
            say(console, line)
    if args.json:
        wrote(console, args.json)
    if args.out:
        wrote(console, args.out)
    if args.profile:
        say(console, timings.line())
    return 1 if rows.flagged_count or rows.unconverged else 0


def _open_source(args: argparse.Namespace, seq: str, timings: Timings) -> tuple[Source, Callable[[Any], FitResult]]:
    """The input of ``eulerlab fit`` as a source of blocks, and the fit of one of its blocks: matrices
    (a :class:`~eulerlab.io.MatrixReader` of :class:`~eulerlab.io.Chunk` s, fitted by :func:`fit`),
    vector observations (a :class:`~eulerlab.io.VectorFile`, fitted by :func:`fit_vectors`) or a
    lazy input (Zarr, Parquet, or anything with ``--scheduler``: :class:`_LazySource`, whose blocks
    dask has fitted already)."""
    path = _input_path(args)
    if args.scheduler is not None or Path(path).suffix.lower() in LAZY_SUFFIXES:
        if args.ulog is not None or args.rosbag is not None:
            raise ValueError(f"{path}: a log is read whole, without --scheduler (Zarr, Parquet and .npy files are "
                             "fitted on a scheduler)")
        return _LazySource(args, seq), _fitted
    if args.quaternions is not None or args.ulog is not None or args.rosbag is not None:
        quats: QuaternionFile | QuaternionReader
        if args.ulog is not None or args.rosbag is not None:
            with timings.phase("read"):
                quats = read_log(args, CHUNK)
        else:  # streamed: a chunk at a time, while fitting
            quats = QuaternionReader(STDIN if path == "-" else path, chunk=CHUNK,
                                     kind=args.format if path == "-" else None)
        layout = quats.layout or args.layout

        def fit_block(ch: QuaternionChunk) -> FitResult:
            return fit_quaternions(ch.quaternions, seq, layout=layout, sigma=args.sigma)

        return quats, fit_block
    if args.vectors is None:
        def fit_matrices(ch: Chunk) -> FitResult:
            return run_fit(ch.matrices, seq, sigma=args.sigma, loss=args.loss, scale=args.scale)

        return _reader(args, CHUNK), fit_matrices
    with timings.phase("read"):
        vectors = read_vectors(args.vectors, chunk=CHUNK)
    n_dir = vectors.body.shape[1]
    if args.weights is not None and len(args.weights) != n_dir:
        raise ValueError(f"--weights has {len(args.weights)} values but {args.vectors} holds {n_dir} "
                         f"direction{'s' if n_dir != 1 else ''} per row; give one weight per direction")

    def fit_rows(ch: VectorChunk) -> FitResult:
        w = ch.weights if ch.weights is not None else args.weights
        return fit_vectors(ch.body, ch.reference, seq, sigma=args.sigma, weights=w, loss=args.loss, scale=args.scale)

    return vectors, fit_rows


#: the FitResult fields that the table, the summary, --json and --out read
_SHOWN = ("angles", "stderr", "residual", "status", "locked", "converged", "kappa", "combination",
          "combination_stderr")


class _LazySource:
    """The input as dask arrays (Zarr, Parquet, or .npy with --scheduler), fitted lazily and
    computed chunk by chunk in row order (:func:`eulerlab._dask.iter_chunks`): a source
    (:class:`~eulerlab.io.Source`) of :class:`_Fitted` blocks."""

    def __init__(self, args: argparse.Namespace, seq: str):
        self.client = None
        if args.scheduler is not None:
            self.client = scheduler_client(args.scheduler)
            self.address = str(getattr(self.client.scheduler, "address", args.scheduler))
        if args.quaternions is not None:
            q, self.stamps = lazy_quaternions(args.quaternions, CHUNK)
            self.res = fit_quaternions(q, seq, layout=args.layout, sigma=args.sigma)
            self.what, self.n = "quaternions", int(q.shape[0])
        elif args.vectors is None:
            m, self.stamps = lazy_matrices(args.file, CHUNK)
            self.res = run_fit(m, seq, sigma=args.sigma, loss=args.loss, scale=args.scale)
            self.what, self.n = "matrices", int(m.shape[0])
        else:
            body, reference, self.stamps = lazy_vectors(args.vectors, CHUNK)
            if args.weights is not None and len(args.weights) != body.shape[1]:
                raise ValueError(f"--weights has {len(args.weights)} values but {args.vectors} holds {body.shape[1]} "
                                 "directions per row; give one weight per direction")
            self.res = fit_vectors(body, reference, seq, sigma=args.sigma, weights=args.weights, loss=args.loss,
                                   scale=args.scale)
            self.what, self.n = "rows of vector observations", int(body.shape[0])
        self.path = _input_path(args)
        angles: Any = self.res.angles  # a dask array
        self.n_chunks = len(angles.chunks[0])

    def __iter__(self) -> Iterator[_Fitted]:
        try:
            for start, res, stamps in iter_chunks(self.res, self.stamps, client=self.client, only=_SHOWN):
                stop = start + len(res.status)
                yield _Fitted(res=res, timestamps=stamps, lines=None, start=start, done=stop, total=self.n)
        finally:
            if self.client is not None:
                self.client.close()

    def describe(self) -> str:
        where = f"on {self.address}" if self.client is not None else "with dask's threads"
        return (f"read {self.n} {self.what} from {self.path} ({self.n_chunks} chunks, fitted {where}"
                + ("; with timestamps" if self.stamps is not None else "") + ")")

    def row_count(self) -> int:
        """The number of rows (the arrays' shape says)."""
        return self.n


@dataclass(frozen=True, kw_only=True)
class _Fitted(RowBlock):
    """A block of a lazy input, already fitted: ``res`` the results of its rows (progress in rows)."""

    res: FitResult

    @property
    def size(self) -> int:
        """The number of rows in the block."""
        return len(self.res.status)


def _fitted(ch: _Fitted) -> FitResult:
    """The fit of a block of a lazy input: dask's, done already."""
    return ch.res


def _print_table(console: Console, args: argparse.Namespace, rows: _Rows, seq: str, unit: str, k: int) -> None:
    from rich.table import Table

    if args.table == "auto" and rows.n <= TABLE_ALL_UP_TO:
        shown = dict(rows.first)
        note = ""
    else:
        shown = {r: c for r, c in rows.first.items() if r < rows.keep}
        shown.update(rows.flagged)
        shown.update({r: c for _, r, c in rows.worst})
        parts = [f"the first {min(rows.keep, rows.n)}"]
        if rows.worst:
            parts.append(f"the {len(rows.worst)} largest residuals")
        if rows.flagged:
            parts.append(f"the first {len(rows.flagged)} flagged")
        note = (f"{len(shown)} of {rows.n} rows: {', '.join(parts)}; --table all shows every row"
                if len(shown) < rows.n else "")
    title = Text(f"eulerlab fit {_input_words(args)} --seq {seq} ({unit}, +- one standard error)")
    table = Table(title=title, caption=Text(note) if note else None)
    for col in _columns(k, rows.has_t):
        table.add_column(col, justify="right" if col.startswith("a") else "left")
    previous = None
    for r in sorted(shown):
        if previous is not None and r != previous + 1:
            table.add_row("...", *[""] * (len(table.columns) - 1))
        table.add_row(*[Text(c) for c in shown[r]])
        previous = r
    console.print(table)


class _PlainTable:
    """``--table all``: every row as plain aligned text, printed chunk by chunk while fitting
    (a rich table of a million rows would take minutes to lay out)."""

    def __init__(self, console: Console):
        self.console = console
        self.widths: list[int] | None = None

    def print(self, cells: list[list[str]], columns: list[str]) -> None:
        if self.widths is None:
            self.widths = [max(len(col), *(len(r[i]) for r in cells)) for i, col in enumerate(columns)]
            cells = [columns, *cells]
        widths = self.widths
        text = "\n".join("  ".join(c.rjust(w) if i else c.ljust(w) for i, (c, w) in enumerate(zip(r, widths))).rstrip()
                         for r in cells)
        self.console.out(text, highlight=False)


def _input_path(args: argparse.Namespace) -> str:
    """The file ``eulerlab fit`` reads: FILE, --vectors or --quaternions."""
    path: str = args.vectors or args.quaternions or args.ulog or args.rosbag or args.file
    return path


def _input_words(args: argparse.Namespace) -> str:
    """The input as the command line gave it: ``FILE``, ``--vectors FILE``, ``--quaternions FILE``,
    ``--ulog FILE`` or ``--rosbag PATH``."""
    for option in ("vectors", "quaternions", "ulog", "rosbag"):
        if getattr(args, option) is not None:
            return f"--{option} {getattr(args, option)}"
    return str(args.file)


def _stdin(args: argparse.Namespace) -> bool:
    """Whether FILE (or ``--quaternions FILE``) is ``-``, standard input, whose format ``--format``
    must name (the readers never guess); ``--format`` names the format of ``-`` only (a file's
    format is its suffix)."""
    quaternions = getattr(args, "quaternions", None)
    option, path = ("FILE", args.file) if quaternions is None else ("--quaternions FILE", quaternions)
    if path == "-":
        if args.format is None:
            raise ValueError(f"{option.removesuffix(' FILE')} - reads standard input, whose format is not guessed: "
                             f"add --format {' or --format '.join(STREAM_KINDS)}")
        if getattr(args, "scheduler", None) is not None:
            raise ValueError("--scheduler fits files (.npy, Zarr, Parquet), not standard input")
        return True
    if args.format is not None:
        raise ValueError(f"--format {args.format} is for {option.removesuffix(' FILE')} - (standard input); the "
                         f"format of {path!r} is its suffix")
    return False


def _reader(args: argparse.Namespace, chunk: int | None = None) -> MatrixReader:
    """The reader of FILE: standard input for ``-`` (as ``--format`` says), else the file by its suffix."""
    size: dict[str, int] = {} if chunk is None else {"chunk": chunk}
    stdin = args.file == "-"
    return MatrixReader(STDIN if stdin else args.file, kind=args.format if stdin else None, **size)


# ------------------------------------------------------------------------------------ posterior
def posterior(args: argparse.Namespace, console: Console) -> int:
    """``eulerlab posterior FILE --seq SEQ --sigma S``: the posterior summary of one matrix."""
    if convention(args.seq).n_axes != 3:
        raise ValueError(f"posterior needs a three-axis sequence (e.g. 'ZYX', 'ZXZ'), got {args.seq!r}")
    _check_sigma(args.sigma)
    require("fit", "eulerlab posterior (emcee)", ("emcee",))
    if args.plot:
        require("plots", "--plot (the corner plot)")
    stdin = _stdin(args)
    check_outputs({"--plot": args.plot, "--json": args.json}, inputs={"FILE": None if stdin else args.file})
    if args.row < 0:
        raise ValueError(f"--row {args.row} is out of range: rows are numbered from 0")
    reader = _reader(args)
    matrix = reader.row(args.row)  # the whole file is read (and checked); only the row is kept
    if matrix is None:
        raise ValueError(f"--row {args.row} is out of range: {args.file} holds {reader.rows} matrices "
                         f"(rows 0-{reader.rows - 1})")
    with progress_bar(console) as bar:
        task = bar.add_task(f"sampling (at least {args.samples} draws, ESS {args.target_ess:g}; emcee steps)",
                            total=None)
        post = sample(matrix, args.seq, sigma=args.sigma, n_samples=args.samples, seed=args.seed,
                      target_ess=args.target_ess, max_seconds=args.max_seconds,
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
    if post.converged:
        verdict = "converged (ESS target and 50 autocorrelation times met)"
    elif args.target_ess == 0:
        verdict = "NOT converged: --target-ess 0 kept --samples draws, fewer than 50 autocorrelation times"
    elif post.seconds >= args.max_seconds:
        verdict = "NOT converged: --max-seconds ran out"
    else:
        verdict = "NOT converged: the chain reached its size limit"
    console.print(f"{len(post.samples)} samples in {post.seconds:.1f} s, {verdict}", markup=False)
    if args.plot:
        corner_plot(post, args.plot)
        wrote(console, args.plot)
    if args.json:  # the summary's angles are in radians whatever is printed: said in the file
        wrote(console, write_json(args.json, {"unit": "rad", **s}))
    return 0 if post.converged else 1  # not converged: a finding, as a failed property is
