"""What the fitting functions return, and the one way each result is written out.

* :class:`FitResult` (:func:`~eulerlab.fitting.fit`, :func:`~eulerlab.fitting.fit_vectors`),
  :class:`SeriesResult`, :class:`PosteriorResult`, :class:`SearchResult` and :class:`Minimum`:
  frozen, keyword-only records (a result is never patched in place; :func:`dataclasses.replace`
  makes a changed copy).
* The serialisation of a fit, used by every writer: :meth:`FitResult.json_rows` (one strict-JSON
  object per row, the rows of ``eulerlab fit --json``, which writes them as
  :meth:`FitResult.json_bytes`, with :meth:`FitResult.json_head` and :meth:`FitResult.json_tail`
  around them) and :meth:`FitResult.columns` (the per-row columns that
  the Zarr / Parquet ``--out`` stores and the HTML report's fit tables hold).
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import dataclass, field, fields, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .. import _dask, ambiguity
from .._json import number_bytes, strict_json

__all__ = ["COLUMNS", "RESULT_NAMES", "FitResult", "Minimum", "PosteriorResult", "SearchResult", "SeriesResult",
           "concatenate", "result_names"]

#: the per-row columns of :meth:`FitResult.columns` (and ``timestamps`` when given), in order
COLUMNS = ("angles", "stderr", "residual", "status", "locked", "converged")

#: optimistix's result names (members of ``optimistix.RESULTS``); a fit's result code is the index
#: here (0: successful, also for the closed form), len(RESULT_NAMES) for a member not listed
RESULT_NAMES = ("successful", "max_steps_reached", "nonlinear_max_steps_reached", "nonlinear_divergence",
                "singular", "breakdown", "stagnation", "conlim", "nonfinite_input", "nonfinite")


def result_names(codes: NDArray[np.int_], good: NDArray[np.bool_]) -> NDArray[np.object_]:
    """(n,) the ``FitResult.result`` column of result codes (n,): the optimistix result names
    ("successful", "max_steps_reached", ...; "unknown" past :data:`RESULT_NAMES`), "" where the row
    was not fitted (``good`` False)."""
    out = np.full(len(codes), "", dtype=object)
    for code in np.unique(codes[good]):
        out[good & (codes == code)] = RESULT_NAMES[code] if code < len(RESULT_NAMES) else "unknown"
    return out


def _empty() -> NDArray[np.float64]:
    return np.empty(0)


@dataclass(frozen=True, kw_only=True)
class FitResult:
    """The fitted angles and their uncertainties, one entry per input matrix (batch shape B).

    Attributes:
        seq: the convention.
        angles: (B, k) radians, in the canonical box.
        stderr: (B, k) standard errors of the angles (radians; inf where not identifiable).
        cov: (B, k, k) covariance of the angles.
        cov_tangent: (B, 3, 3) covariance of the tangent vector w (R = R_hat exp(hat(w))).
        sigma: (B,) entry noise used: as given, or estimated from the residuals.
        residual: (B,) the root-sum-square misfit |M - R_hat|_F.
        rotation: (B, 3, 3) the fitted rotation R_hat.
        converged: (B,) the solver reached its tolerance (``result == "successful"``; always, for
            the rows the closed form fitted).
        status: (B,) "ok" or why the row was not fitted ("non-finite", "reflection", ...).
        lock_distance: (B,) radians from R_hat to the nearest locked rotation.
        locked: (B,) the data cannot tell R_hat from a locked rotation (distance < 3 sd).
        combination: (B,) the identifiable combination a1 + kappa * a3 (radians), three axes only.
        kappa: (B,) +1 (sum) or -1 (difference).
        combination_stderr: (B,) its standard error.
        result: (B,) the optimistix result name per row ("successful", "max_steps_reached", ...);
            "successful" for the rows the closed form fitted, "" for rows not fitted.
        loss_weights: the final weight the loss gave each number, times none of the user's
            ``weights`` (1 under "l2"; small for the outliers a robust loss discounts): (B, k), one
            per direction, for :func:`~eulerlab.fitting.fit_vectors`; (B, 3, 3), one per entry, for
            :func:`~eulerlab.fitting.fit` with a robust loss; empty for ``fit`` with ``loss="l2"``.

    A lazy fit (of a dask array) holds dask arrays in these fields until :meth:`compute`.
    """

    seq: str
    angles: NDArray[np.float64]
    stderr: NDArray[np.float64]
    cov: NDArray[np.float64]
    cov_tangent: NDArray[np.float64]
    sigma: NDArray[np.float64]
    residual: NDArray[np.float64]
    rotation: NDArray[np.float64]
    converged: NDArray[np.bool_]
    status: NDArray[np.object_]
    lock_distance: NDArray[np.float64]
    locked: NDArray[np.bool_]
    combination: NDArray[np.float64] = field(default_factory=_empty)
    kappa: NDArray[np.float64] = field(default_factory=_empty)
    combination_stderr: NDArray[np.float64] = field(default_factory=_empty)
    result: NDArray[np.object_] = field(default_factory=lambda: np.empty(0, dtype=object))
    loss_weights: NDArray[np.float64] = field(default_factory=_empty)

    def compute(self, **kwargs: Any) -> FitResult:
        """This result with every lazy (dask) field computed, in one ``dask.compute`` (keyword
        arguments go to it, e.g. ``scheduler=``); itself when nothing is lazy."""
        out: FitResult = _dask.compute_fields(self, **kwargs)
        return out

    def identifiable(self, i: int = 0, *, degrees: bool = False) -> str:
        """A one-line description of what the data fix for item ``i`` (in radians or degrees)."""
        if self.kappa.size == 0:
            return "all angles"
        name = "a1 + a3" if self.kappa.ravel()[i] > 0 else "a1 - a3"
        scale, unit = (180 / math.pi, "deg") if degrees else (1.0, "rad")
        value, err = self.combination.ravel()[i] * scale, self.combination_stderr.ravel()[i] * scale
        return f"{name} = {value:.6g} +- {err:.2g} {unit}"

    def fitted(self) -> NDArray[np.bool_]:
        """(B,) the rows that were fitted: a finite residual ("ok", and the underdetermined vector
        sets, which are fitted with infinite standard errors)."""
        out: NDArray[np.bool_] = np.isfinite(self.residual)
        return out

    def head(self, n: int) -> FitResult:
        """The first ``n`` rows of a batched result (every per-row field cut; the rest as is)."""
        return replace(self, **{f.name: getattr(self, f.name)[:n] for f in fields(self)
                                if _per_row(getattr(self, f.name), n)})

    def first(self) -> FitResult:
        """The fields of the first row, unbatched (a single matrix in gives a single result out)."""
        return replace(self, **{f.name: getattr(self, f.name)[0] for f in fields(self)
                                if isinstance(getattr(self, f.name), np.ndarray) and getattr(self, f.name).size})

    def columns(self, timestamps: NDArray[np.float64] | None = None) -> dict[str, NDArray[Any]]:
        """The per-row columns that the stores and reports hold, in :data:`COLUMNS` order:
        ``angles`` (n, k) and ``stderr`` (n, k) radians, ``residual`` (n,), ``status`` (n,) str,
        ``locked`` and ``converged`` (n,) bool, and ``timestamps`` (n,) float64 when given."""
        k = self.angles.shape[-1]
        out: dict[str, NDArray[Any]] = {
            "angles": np.asarray(self.angles, dtype=np.float64).reshape(-1, k),
            "stderr": np.asarray(self.stderr, dtype=np.float64).reshape(-1, k),
            "residual": np.asarray(self.residual, dtype=np.float64).reshape(-1),
            "status": np.asarray(self.status, dtype=str).reshape(-1),
            "locked": np.asarray(self.locked, dtype=bool).reshape(-1),
            "converged": np.asarray(self.converged, dtype=bool).reshape(-1),
        }
        if timestamps is not None:
            out["timestamps"] = np.asarray(timestamps, dtype=np.float64).reshape(-1)
        return out

    def json_rows(self, start: int = 0, *, lines: NDArray[np.int64] | None = None,
                  timestamps: NDArray[np.float64] | None = None, scale: float = 1.0) -> list[str]:
        """One strict-JSON object per row (the rows of ``eulerlab fit --json``), numbered from
        ``start``: ``row``, ``line`` (given ``lines``, the CSV line of each row), ``t`` (given
        ``timestamps``), ``status``, ``angles`` and ``stderr`` (times ``scale``: 1 for radians),
        ``residual``, ``locked``, ``converged`` and, near the lock, ``identifiable``. Rows that were
        not fitted have null angles (``status`` says why); a non-finite value of a fitted row (an
        infinite standard error at the lock) is null with a ``<key>_nonfinite`` sibling
        (:func:`eulerlab._json.strict_json`)."""
        text = self.json_text(start, lines=lines, timestamps=timestamps, scale=scale)
        return text.split(",\n") if text else []

    def json_text(self, start: int = 0, *, lines: NDArray[np.int64] | None = None,
                  timestamps: NDArray[np.float64] | None = None, scale: float = 1.0) -> str:
        """The rows of :meth:`json_rows` joined by ``",\n"`` (no newline inside a row): :meth:`json_bytes`
        as text."""
        return self.json_bytes(start, lines=lines, timestamps=timestamps, scale=scale).decode()

    def json_bytes(self, start: int = 0, *, lines: NDArray[np.int64] | None = None,
                   timestamps: NDArray[np.float64] | None = None, scale: float = 1.0) -> bytes:
        """The rows of :meth:`json_rows` joined by ``b",\n"``, as the ASCII bytes that ``--json``
        writes. The common row (fitted, finite, not near the lock) is formatted column by column, all
        rows at once, its numbers by ``orjson`` (:func:`eulerlab._json.number_bytes`); the other rows
        (not fitted, a non-finite number, near the lock) go one by one through the strict-JSON encoder
        and are placed between them in row order."""
        status = np.asarray(self.status, dtype=object).reshape(-1)
        n = len(status)
        if n == 0:
            return b""
        k = self.angles.shape[-1]
        angles = np.asarray(self.angles, dtype=np.float64).reshape(n, k) * scale
        stderr = np.asarray(self.stderr, dtype=np.float64).reshape(n, k) * scale
        residual = np.asarray(self.residual, dtype=np.float64).reshape(n)
        locked = np.asarray(self.locked, dtype=bool).reshape(n)
        converged = np.asarray(self.converged, dtype=bool).reshape(n)
        stamps = None if timestamps is None else np.asarray(timestamps, dtype=np.float64).reshape(n)
        fast = (np.isfinite(angles).all(axis=1) & np.isfinite(stderr).all(axis=1) & np.isfinite(residual)
                & ~locked & (status == "ok"))
        if stamps is not None:
            fast &= np.isfinite(stamps)
        careful = {j: self._json_row(j, start, lines, stamps, angles, stderr, residual, locked, converged, status,
                                     scale).encode()
                   for j in np.flatnonzero(~fast).tolist()}
        if len(careful) == n:
            return b",\n".join(careful.values())
        return _fast_rows(np.flatnonzero(fast), start, lines, stamps, angles, stderr, residual, converged, careful)

    @staticmethod
    def json_head(**head: object) -> str:
        """The start of the ``--json`` document of a fit: the ``head`` keys (file, kind, seq, unit,
        sigma, loss), then the opening of the ``"rows"`` list (the rows of :meth:`json_text` follow,
        joined by ``",\n"``)."""
        return json.dumps(head, allow_nan=False)[:-1] + ', "rows": [\n'

    @staticmethod
    def json_tail(summary: Mapping[str, object]) -> str:
        """The end of the ``--json`` document: the close of ``"rows"`` and the ``"summary"`` object
        (read, fitted, flagged, reasons, near_lock, not_converged)."""
        return '\n], "summary": ' + json.dumps(summary, allow_nan=False) + "}\n"

    def _json_row(self, j: int, start: int, lines: NDArray[np.int64] | None, stamps: NDArray[np.float64] | None,
                  angles: NDArray[np.float64], stderr: NDArray[np.float64], residual: NDArray[np.float64],
                  locked: NDArray[np.bool_], converged: NDArray[np.bool_], status: NDArray[np.object_],
                  scale: float) -> str:
        """Row ``j`` through the generic strict-JSON encoder (rows not fitted, non-finite numbers,
        rows near the lock)."""
        row: dict[str, Any] = {"row": start + j}
        if lines is not None:
            row["line"] = int(lines[j])
        if stamps is not None:
            row["t"] = float(stamps[j])
        row["status"] = status[j]
        if np.isfinite(residual[j]):
            row.update(angles=angles[j].tolist(), stderr=stderr[j].tolist(), residual=float(residual[j]))
        else:
            row.update(angles=None, stderr=None, residual=None)
        row.update(locked=bool(locked[j]), converged=bool(converged[j]))
        if locked[j] and self.kappa.size:
            row["identifiable"] = self.identifiable(j, degrees=scale != 1.0)
        return _ENCODE(strict_json(row))


_ENCODE = json.JSONEncoder(allow_nan=False, separators=(", ", ": ")).encode


def _fast_rows(idx: NDArray[np.intp], start: int, lines: NDArray[np.int64] | None,
               stamps: NDArray[np.float64] | None, angles: NDArray[np.float64], stderr: NDArray[np.float64],
               residual: NDArray[np.float64], converged: NDArray[np.bool_], careful: Mapping[int, bytes]) -> bytes:
    """The rows of a block joined by ``b",\n"``: the common rows ``idx`` (fitted, finite, not near
    the lock; ascending) built column by column, with the ``careful`` rows (row index -> its text)
    put in their places. Each column's texts (:func:`~eulerlab._json.number_bytes`: one orjson call
    per column) and the constant text between them are interleaved in one list and joined once, so
    no Python code runs per common row; a careful row rides in the opening piece of the common row
    after it (or in the tail)."""
    m = len(idx)
    opening: list[bytes] | bytes = b'{"row": '
    tail = b""
    if careful:
        before = np.searchsorted(idx, np.fromiter(careful, dtype=np.intp, count=len(careful))).tolist()
        groups: dict[int, list[bytes]] = {}
        for at, text in zip(before, careful.values()):
            groups.setdefault(at, []).append(text)
        openings = [b'{"row": '] * m
        for at, texts in groups.items():
            if at == m:
                tail = b",\n" + b",\n".join(texts)
            else:
                openings[at] = b",\n".join(texts) + b',\n{"row": '
        opening = openings
    every = len(idx) == len(angles)  # no careful row: the columns as they are, without a copy
    pieces: list[list[bytes] | bytes] = [opening, number_bytes(idx + start)]
    if lines is not None:
        pieces += [b', "line": ', number_bytes(np.asarray(lines) if every else np.asarray(lines)[idx])]
    if stamps is not None:
        pieces += [b', "t": ', number_bytes(stamps if every else stamps[idx])]
    pieces += [b', "status": "ok", "angles": [', number_bytes(angles if every else angles[idx]), b'], "stderr": [',
               number_bytes(stderr if every else stderr[idx]), b'], "residual": ',
               number_bytes(residual if every else residual[idx])]
    done = converged if every else converged[idx]
    if done.all():  # the usual case: one constant piece
        pieces.append(b', "locked": false, "converged": true},\n')
    else:
        pieces += [b', "locked": false, "converged": ', [_CONVERGED[c] for c in done.tolist()]]
    width = len(pieces)
    parts: list[bytes] = [b""] * (m * width)
    for i, piece in enumerate(pieces):
        parts[i::width] = [piece] * m if isinstance(piece, bytes) else piece
    parts[-1] = parts[-1][:-2]  # no separator after the last common row
    return b"".join(parts) + tail


#: the end of a common row, by its ``converged`` value
_CONVERGED = {True: b"true},\n", False: b"false},\n"}


def _per_row(value: object, n: int) -> bool:
    return isinstance(value, np.ndarray) and value.ndim > 0 and len(value) > n


def concatenate(parts: list[FitResult]) -> FitResult:
    """One :class:`FitResult` of the rows of several batched ones (same convention), in order."""
    if not parts:
        raise ValueError("concatenate needs at least one FitResult")
    seqs = {p.seq for p in parts}
    if len(seqs) > 1:
        raise ValueError(f"cannot concatenate fits of different conventions: {sorted(seqs)}")
    values = {f.name: np.concatenate([getattr(p, f.name) for p in parts]) for f in fields(FitResult) if f.name != "seq"}
    return FitResult(seq=parts[0].seq, **values)


@dataclass(frozen=True, kw_only=True)
class SeriesResult:
    """A continuous trajectory: ``angles`` (N, k) radians, unwrapped (may leave (-pi, pi]);
    ``near_lock`` (N,) flags; ``fit`` the per-sample :class:`FitResult` (canonical angles);
    ``timestamps`` (N,) as given, or None."""

    seq: str
    angles: NDArray[np.float64]
    near_lock: NDArray[np.bool_]
    fit: FitResult
    timestamps: NDArray[np.float64] | None = None

    def compute(self, **kwargs: Any) -> SeriesResult:
        """This result with every lazy (dask) array computed, its fit's too, in one
        ``dask.compute`` (keyword arguments go to it); itself when nothing is lazy."""
        lazy = {name: getattr(self, name) for name in ("angles", "near_lock", "timestamps")
                if _dask.is_dask(getattr(self, name))}
        fit_lazy = {f.name: getattr(self.fit, f.name) for f in fields(self.fit)
                    if _dask.is_dask(getattr(self.fit, f.name))}
        if not lazy and not fit_lazy:
            return self
        import dask

        done = dask.compute(*lazy.values(), *fit_lazy.values(), **kwargs)
        own, theirs = dict(zip(lazy, done[: len(lazy)])), dict(zip(fit_lazy, done[len(lazy):]))
        return replace(self, fit=replace(self.fit, **theirs), **own)


@dataclass(frozen=True, kw_only=True)
class PosteriorResult:
    """Samples of the angles and their diagnostics.

    Attributes:
        seq: the convention.
        samples: (n, 3) radians, unwrapped around the MLE.
        mle: (3,) the maximum-likelihood angles (the SVD projection's).
        tau: (3,) integrated autocorrelation time of each angle (in steps of one walker).
        ess: (3,) effective sample size of each angle.
        acceptance: mean acceptance fraction of the walkers (exact: of the rejection sampler).
        kappa: the identifiable combination is ``a1 + kappa * a3`` near the lock on the MLE's side.
        combination: (n,) samples of that combination; ``combination_tau``, ``combination_ess``.
        n_walkers: emcee walkers (``samples`` holds whole steps of all of them, step-major; 1 for
            the exact sampler, whose draws are independent).
        converged: every angle and the combination reached ``target_ess`` and the chain is longer
            than 50 integrated autocorrelation times (False: ``max_seconds`` ran out first).
        seconds: wall time spent sampling.
    """

    seq: str
    samples: NDArray[np.float64]
    mle: NDArray[np.float64]
    tau: NDArray[np.float64]
    ess: NDArray[np.float64]
    acceptance: float
    kappa: int
    combination: NDArray[np.float64]
    combination_tau: float
    combination_ess: float
    n_walkers: int
    converged: bool = True
    seconds: float = 0.0

    def summary(self, level: float = 0.95) -> dict[str, Any]:
        """Circular means, central intervals at ``level``, the ridge direction (the principal axis
        of the outer angles' covariance, normalised) and the identifiable combination (the JSON
        of ``eulerlab posterior --json``)."""
        lo_q, hi_q = (1 - level) / 2, 1 - (1 - level) / 2
        out: dict[str, Any] = {"seq": self.seq, "level": level, "angles": []}
        for k in range(3):
            x = self.samples[:, k]
            mean = float(np.angle(np.mean(np.exp(1j * x))))
            d = ambiguity.wrap(x - mean)
            out["angles"].append({"mean": mean, "sd": float(np.std(d)),
                                  "interval": [mean + float(np.quantile(d, lo_q)), mean + float(np.quantile(d, hi_q))],
                                  "ess": float(self.ess[k]), "tau": float(self.tau[k])})
        outer = np.stack([ambiguity.wrap(self.samples[:, i] - out["angles"][i]["mean"]) for i in (0, 2)])
        vals, vecs = np.linalg.eigh(np.cov(outer))
        ridge = vecs[:, -1] * np.sign(vecs[0, -1] or 1.0)
        c = self.combination
        cm = float(np.angle(np.mean(np.exp(1j * c))))
        dc = ambiguity.wrap(c - cm)
        elongation = float(math.sqrt(vals[-1] / max(vals[0], 1e-300)))
        out["ridge"] = {"direction (a1, a3)": ridge.tolist(), "elongation": elongation}
        out["identifiable"] = {"combination": "a1 + a3" if self.kappa > 0 else "a1 - a3", "mean": cm,
                               "sd": float(np.std(dc)),
                               "interval": [cm + float(np.quantile(dc, lo_q)), cm + float(np.quantile(dc, hi_q))],
                               "ess": self.combination_ess}
        out["acceptance"] = self.acceptance
        return out

    def to_arviz(self) -> Any:
        """The samples as arviz InferenceData (``pip install arviz``)."""
        try:
            import arviz
        except ImportError:
            raise ImportError("to_arviz needs arviz: pip install arviz") from None
        chains = self.samples.reshape(-1, self.n_walkers, 3).transpose(1, 0, 2)
        return arviz.from_dict(posterior={f"a{k + 1}": chains[..., k] for k in range(3)})


@dataclass(frozen=True, kw_only=True)
class Minimum:
    """One local minimum: ``angles`` (radians), ``misfit`` = |M - R(angles)|_F^2, and how found
    (the nlopt ``algorithm`` and its result ``code``)."""

    angles: tuple[float, ...]
    misfit: float
    algorithm: str
    code: int


@dataclass(frozen=True, kw_only=True)
class SearchResult:
    """The best minimum (``angles`` radians, ``misfit``, ``algorithm``) and, for a global search,
    all distinct minima, best first (``members``)."""

    seq: str
    angles: NDArray[np.float64]
    misfit: float
    algorithm: str
    members: list[Minimum] = field(default_factory=list)
