"""Dask arrays in, dask arrays out, on dask's threads and on a real ``distributed.LocalCluster`` (two
worker processes): lazy results equal to the numpy path bit for bit wherever the chunk edges fall (at
the lock too; each call on the cluster too),
bad rows as per-row statuses, errors that name the chunk, nothing computed before ``.compute()``, and
a worker killed mid-run costs retried tasks, never a row."""

from __future__ import annotations

import contextlib
import json
import os
import subprocess
import sys
import time
import warnings
from collections.abc import Callable, Iterator
from dataclasses import fields
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import eulerlab
from eulerlab import so3
from eulerlab.fitting import fit, fit_quaternions, fit_series, fit_series_quaternions, fit_series_vectors, fit_vectors

da = pytest.importorskip("dask.array", reason="the Dask paths need the dask extra (pip install 'eulerlab[dask]')")
dask = pytest.importorskip("dask")
distributed = pytest.importorskip("distributed")

N = 600
LOCK = 300  # the row whose pitch is +90 deg exactly
CHUNKINGS = {
    "one-chunk": (N,),
    "edge-at-the-lock": (LOCK, N - LOCK),
    "edge-after-the-lock": (LOCK + 1, N - LOCK - 1),
    "uneven": (1, 13, 250, 36, 200, 100),
    "rows-of-7": (7,) * 85 + (5,),
}
pytestmark = pytest.mark.xdist_group("dask-cluster")  # one cluster per xdist worker, not one per test


@pytest.fixture(scope="module")
def client() -> Iterator[Any]:
    from eulerlab.conformance._distributed import LOST_WORKER_TIMEOUT

    # a task may kill 2 workers, not 4 (the default allowed-failures 3): each death restarts a worker
    # process, and the test of a cell that kills every worker it runs on need not pay for 4; no
    # profiler sampling each worker's threads every 10 ms, no event-loop health check every 20 ms:
    # together 0.1 CPU-s a second while the cluster waits for a test, and no test reads
    # them; and a worker killed by a test is waited for as long as its restart takes (the default
    # 15 s, on a loaded machine, closed its nanny and left one worker for the tests after)
    quiet = {"distributed.worker.profile.enabled": False, "distributed.admin.tick.interval": "1s"}
    with dask.config.set({"distributed.scheduler.allowed-failures": 1, **quiet,
                          "distributed.deploy.lost-worker-timeout": LOST_WORKER_TIMEOUT}):
        cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                                           silence_logs=40)
        with distributed.Client(cluster) as c:
            yield c
        cluster.close()


@pytest.fixture(scope="module")
def data() -> dict[str, np.ndarray]:
    """A trajectory through pitch = +90 deg (row LOCK exactly): noisy matrices (row 40 NaN, row 41 a
    reflection), vector observations (row 50 NaN) and quaternions, w first, of either sign (row 60
    NaN, row 61 zero)."""
    rng = np.random.default_rng(1)
    t = np.linspace(-1, 1, N)
    angles = np.column_stack([0.3 + 0.5 * t, np.pi / 2 - 0.4 * np.abs(t) * np.sign(t), -0.2 + 0.1 * t])
    angles[LOCK, 1] = np.pi / 2
    rot = eulerlab.compose(angles, "ZYX")
    m = rot + 1e-3 * rng.normal(size=rot.shape)
    m[40, 0, 0] = np.nan
    m[41] = -m[41]
    ref = np.array([[0.0, 0.0, 1.0], [0.5, 0.0, 0.75**0.5], [0.0, 1.0, 0.0]])
    body = np.einsum("nji,kj->nki", rot, ref) + 1e-3 * rng.normal(size=(N, 3, 3))
    body[50, 1, 2] = np.nan
    q = eulerlab.compose_quaternion(angles, "ZYX", scalar_first=True) * rng.choice([-1.0, 1.0], size=(N, 1))
    q += 1e-3 * rng.normal(size=q.shape)
    q[60, 2] = np.nan
    q[61] = 0.0
    return {"angles": angles, "matrices": m, "body": body, "reference": np.broadcast_to(ref, (N, 3, 3)).copy(),
            "quaternions": q}


def _lazy(x: np.ndarray, chunks: tuple[int, ...]) -> Any:
    return da.from_array(x, chunks=(chunks, *x.shape[1:]))


def _same(got: Any, want: Any, what: str) -> None:
    """Every array field of two results equal bit for bit (NaN where NaN)."""
    if isinstance(want, np.ndarray):
        same = (got == want).all() if want.dtype.kind in "OUb" else np.array_equal(got, want, equal_nan=True)
        if not same:
            numeric = want.dtype.kind in "fiuc" and got.shape == want.shape
            diff = f"max diff {np.nanmax(np.abs(got - want)):.3g}" if numeric else f"{got!r} vs {want!r}"
            raise AssertionError(f"{what}: differs from the numpy path ({diff})")
        return
    for f in fields(want):
        w = getattr(want, f.name)
        if isinstance(w, np.ndarray) or hasattr(w, "__dataclass_fields__"):
            _same(getattr(got, f.name), w, f"{what}.{f.name}")


CASES = {
    "compose": lambda d, lz: eulerlab.compose(lz(d["angles"]), "ZYX"),
    "decompose": lambda d, lz: eulerlab.decompose(lz(d["matrices"]), "ZYX", invalid="nan", tol=0.01),
    "decompose-reference": lambda d, lz: eulerlab.decompose(lz(d["matrices"]), "ZYX", invalid="nan", tol=0.01,
                                                             reference=lz(d["angles"])),
    "project": lambda d, lz: so3.project(lz(d["matrices"])),
    "fit": lambda d, lz: fit(lz(d["matrices"]), "ZYX"),
    "fit-sigma-per-row": lambda d, lz: fit(lz(d["matrices"]), "ZYX", sigma=np.linspace(1e-3, 2e-3, N)),
    "fit-huber": lambda d, lz: fit(lz(d["matrices"]), "ZYX", loss="huber", sigma=1e-3),
    "fit_vectors": lambda d, lz: fit_vectors(lz(d["body"]), lz(d["reference"]), "ZYX", weights=[1.0, 0.5, 2.0]),
    "fit_series": lambda d, lz: fit_series(lz(d["matrices"]), "ZYX"),
    "fit_series-smooth": lambda d, lz: fit_series(lz(d["matrices"]), "ZYX", smooth=5),
    "fit_series_vectors-smooth": lambda d, lz: fit_series_vectors(lz(d["body"]), lz(d["reference"]), "ZYX",
                                                                  smooth=7, sigma=1e-3),
    "fit_quaternions": lambda d, lz: fit_quaternions(lz(d["quaternions"]), "XYZ", sigma=1e-3),
    "fit_quaternions-sigma-per-row": lambda d, lz: fit_quaternions(lz(d["quaternions"]), "ZYX",
                                                                   sigma=np.linspace(1e-3, 2e-3, N)),
    "fit_series_quaternions": lambda d, lz: fit_series_quaternions(lz(d["quaternions"]), "ZYX", sigma=1e-3),
    "fit_series_quaternions-smooth": lambda d, lz: fit_series_quaternions(lz(d["quaternions"]), "ZYX", smooth=5,
                                                                          sigma=1e-3),
}


def _quietly(run: Callable[[], Any]) -> Any:
    """``run()``, its warnings ignored: decompose warns of rows not orthogonal to 1e-6, the same on
    every path (on a cluster the warnings stay in the workers)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return run()


def _numpy(case: str, d: dict[str, np.ndarray]) -> Any:
    return _quietly(lambda: CASES[case](d, lambda x: x))


#: the cases that are one map_blocks call; the iterative fits on 86 chunks of 7 rows (40-110 s each under
#: load) are left to `make test-all`, their tiny chunks covered here by "uneven" (a chunk of 1 row)
_BLOCKWISE = ("compose", "decompose", "decompose-reference", "project")


def _long(case: str, chunking: str) -> bool:
    return chunking == "rows-of-7" and case not in _BLOCKWISE and not case.startswith("fit_quaternions")  # no solver


@pytest.mark.parametrize("case, chunking", [pytest.param(case, chunking, id=f"{case}-{chunking}")
                                            for chunking in CHUNKINGS for case in CASES if not _long(case, chunking)])
def test_dask_results_equal_the_numpy_path(data: dict[str, np.ndarray], case: str, chunking: str) -> None:
    """Wherever the chunk edges fall, on dask's threads (the scheduler does not move an edge; the
    long cases run on the cluster, in `make test-all`)."""
    lazy = CASES[case](data, lambda x: _lazy(x, CHUNKINGS[chunking]))
    with dask.config.set(scheduler="threads"):  # not the module's cluster, the default once it runs
        got = _quietly(lazy.compute)
    _same(got, _numpy(case, data), f"{case} [{chunking}]")


@pytest.mark.parametrize("case, chunking", [
    pytest.param(case, chunking, id=f"{case}-{chunking}", marks=[] if chunking == "uneven" else [pytest.mark.slow])
    for chunking in CHUNKINGS for case in CASES])
def test_the_cluster_computes_what_the_numpy_path_does(client: Any, data: dict[str, np.ndarray], case: str,
                                                       chunking: str) -> None:
    """Each call's graph pickled to two worker processes and computed there, bit for bit as in this
    process: in `make test` on the "uneven" chunks (one of 1 row, an edge at the lock), each call
    compiled in both workers (measured 2026-12-25: 30 CPU-s for 66 cases on the cluster, 9 on
    threads); every chunking in `make test-all`."""
    lazy = CASES[case](data, lambda x: _lazy(x, CHUNKINGS[chunking]))
    _same(_quietly(lazy.compute), _numpy(case, data), f"{case} [{chunking}] on the cluster")


#: the calls whose graph is checked layer by layer: one task per chunk in each layer eulerlab adds
_GRAPHED = ("compose", "decompose", "decompose-reference", "project", "fit", "fit_quaternions")


@pytest.mark.parametrize("case, chunking", [pytest.param(case, chunking, id=f"{case}-{chunking}")
                                            for chunking in CHUNKINGS for case in _GRAPHED])
def test_the_graph_is_dask_blockwise_one_task_per_chunk(data: dict[str, np.ndarray], case: str, chunking: str) -> None:
    """Every layer above the inputs' is a blockwise (map_blocks) layer, or a view that takes an axis
    of length 1 off, of one task per chunk: no delayed call per chunk, no from_delayed and
    concatenate; a fit's per-field layers read the one fit task of their chunk."""
    from dask.blockwise import Blockwise

    chunks = CHUNKINGS[chunking]
    given: list[Any] = []

    def lazy_input(x: np.ndarray) -> Any:
        given.append(_lazy(x, chunks))
        return given[-1]

    lazy = CASES[case](data, lazy_input)
    outs = [a for a in ([lazy] if isinstance(lazy, da.Array) else [getattr(lazy, f.name) for f in fields(lazy)])
            if isinstance(a, da.Array)]
    inputs = {name for a in given for name in a.dask.layers}
    layers = {name: layer for a in outs for name, layer in a.dask.layers.items() if name not in inputs}
    what = f"{case} [{chunking}]"
    odd = {name.rsplit("-", 1)[0]: type(layer).__name__ for name, layer in layers.items()
           if not isinstance(layer, Blockwise) and not name.startswith("getitem-")}
    assert not odd, f"{what}: expected blockwise layers (and getitem views) only, got {odd}"
    sizes = {name.rsplit("-", 1)[0]: len(layer) for name, layer in layers.items() if len(layer) != len(chunks)}
    assert not sizes, f"{what}: expected {len(chunks)} tasks (one per chunk) in each layer, got {sizes}"
    keys = [key for layer in layers.values() for key in layer if not isinstance(key, tuple)]
    assert not keys, f"{what}: expected only array chunks in the graph, got the delayed tasks {keys[:3]}"


@pytest.mark.parametrize("path", ["fit", "fit_series_vectors-smooth"])
@pytest.mark.parametrize("chunking", CHUNKINGS)
def test_each_chunk_is_fitted_once(monkeypatch: pytest.MonkeyPatch, data: dict[str, np.ndarray], chunking: str,
                                   path: str) -> None:
    """Under the synchronous scheduler, computing every lazy field calls the fitting function once
    per chunk (with the overlapped series: on the chunk and half a window of each neighbour)."""
    from eulerlab.fitting import _fit, _series

    module, name = (_fit, "fit") if path == "fit" else (_series, "_vector_frames")
    real = getattr(module, name)
    rows: list[int] = []

    def counted(*args: Any, **kwargs: Any) -> Any:
        rows.append(len([*args, *kwargs.values()][0]))  # the rows (matrices, or body), by position or name
        return real(*args, **kwargs)

    monkeypatch.setattr(module, name, counted)
    lazy = CASES[path](data, lambda x: _lazy(x, CHUNKINGS[chunking]))
    rows.clear()  # the one-row probe that gave the fields' shapes
    lazy.compute(scheduler="sync")
    chunks = (lazy.fit if path != "fit" else lazy).angles.chunks[0]  # the series' chunks merged to half a window
    half = 0 if path == "fit" else 7 // 2  # CASES' smooth=7
    want = [c + half * ((i > 0) + (i < len(chunks) - 1)) for i, c in enumerate(chunks)]
    assert sorted(rows) == sorted(want), f"{path} [{chunking}]: expected one fit per chunk, of {want} rows, " \
                                         f"got {len(rows)} fits of {rows} rows"


@pytest.mark.parametrize("chunking", CHUNKINGS)
def test_an_error_in_a_middle_chunk_names_its_row_in_the_whole_array(data: dict[str, np.ndarray],
                                                                      chunking: str) -> None:
    """A bad row in the middle of the middle chunk: the error names that chunk's rows and the row
    counted in the whole array (the numpy function saw the chunk only)."""
    chunks = CHUNKINGS[chunking]
    edges = np.cumsum((0, *chunks)).tolist()
    start, stop = edges[len(chunks) // 2], edges[len(chunks) // 2 + 1]
    row = (start + stop) // 2
    m = eulerlab.compose(data["angles"], "ZYX")
    m[row] = -m[row]
    lazy = eulerlab.decompose(_lazy(m, chunks), "ZYX")  # invalid="raise"
    want = f"in the dask chunk of rows {start}..{stop - 1}: matrix[{row}] is a reflection"
    with pytest.raises(ValueError) as raised:
        lazy.compute(scheduler="sync")
    assert str(raised.value).startswith(want), f"[{chunking}]: expected {want!r}..., got {str(raised.value)!r}"


def test_results_are_lazy(data: dict[str, np.ndarray]) -> None:
    """Nothing runs before compute: an input whose chunks would raise when loaded passes through."""
    import dask

    def boom() -> np.ndarray:
        raise RuntimeError("loaded before compute")

    poisoned = da.from_delayed(dask.delayed(boom)(), shape=(N, 3, 3), dtype=np.float64)
    res = fit(poisoned, "ZYX")
    assert isinstance(res.angles, da.Array) and isinstance(res.status, da.Array)
    assert isinstance(fit_series(poisoned, "ZYX", smooth=3).angles, da.Array)
    assert isinstance(eulerlab.decompose(poisoned, "ZYX"), da.Array)
    with pytest.raises(RuntimeError, match="loaded before compute"):
        res.compute(scheduler="sync")


@pytest.mark.parametrize("chunking", [pytest.param(c, marks=[pytest.mark.slow] if c == "rows-of-7" else [])
                                      for c in CHUNKINGS])  # 86 chunks: 5 CPU-s, the others cover the pooling
def test_fit_quaternions_pools_sigma_over_the_whole_array(data: dict[str, np.ndarray], chunking: str) -> None:
    """sigma=None: the noise the norms give, pooled over every chunk (not chunk by chunk), so the
    lazy fit is the numpy path's up to the pooled sum's order (a few ulps); angles bit for bit."""
    want = fit_quaternions(data["quaternions"], "ZYX")
    got = fit_quaternions(_lazy(data["quaternions"], CHUNKINGS[chunking]), "ZYX").compute()
    assert np.array_equal(got.angles, want.angles, equal_nan=True), f"[{chunking}]: angles differ"
    assert (got.status == want.status).all(), f"[{chunking}]: statuses differ"
    for name in ("sigma", "stderr"):
        g, w = getattr(got, name), getattr(want, name)
        assert np.allclose(g, w, rtol=1e-13, atol=0, equal_nan=True), (
            f"[{chunking}]: {name} differs from the numpy path's by up to {np.nanmax(np.abs(g / w - 1)):.3g}, "
            "relative; expected at most 1e-13")


@pytest.mark.parametrize("norms", ["drifted", "unit"])
@pytest.mark.parametrize("chunking", ["edge-at-the-lock", "uneven"])
def test_a_smoothed_quaternion_series_pools_sigma_as_the_numpy_path(data: dict[str, np.ndarray], chunking: str,
                                                                     norms: str) -> None:
    """fit_series_quaternions(smooth=5) without sigma: the norms pooled over the whole array (drifted:
    to a few ulps of numpy's), or the windows' scatter (unit norms: bit for bit), a window with no
    good neighbour taking the series' scatter (rows 59 and 62 sit beside the NaN and zero rows)."""
    q = data["quaternions"].copy()
    if norms == "unit":
        q /= np.linalg.norm(q, axis=1, keepdims=True)
        q[[58, 63]] = np.nan  # rows 59 and 62: windows of 3 with themselves alone
    smooth = 3 if norms == "unit" else 5
    want = fit_series_quaternions(q, "ZYX", smooth=smooth)
    got = fit_series_quaternions(_lazy(q, CHUNKINGS[chunking]), "ZYX", smooth=smooth).compute()
    assert np.array_equal(got.angles, want.angles, equal_nan=True), f"[{chunking}]: angles differ"
    assert (got.fit.status == want.fit.status).all(), f"[{chunking}]: statuses differ"
    rtol = 1e-13 if norms == "drifted" else 0.0
    g, w = got.fit.stderr, want.fit.stderr
    assert np.allclose(g, w, rtol=rtol, atol=0, equal_nan=True), (
        f"[{chunking}]: stderr differs from the numpy path's by up to {np.nanmax(np.abs(g / w - 1)):.3g}, "
        f"relative; expected at most {rtol:g}")
    if norms == "unit":
        alone = want.fit.stderr[[59, 62]]
        assert np.isfinite(alone).all() and (alone > 0).all(), f"rows without a good neighbour: stderr {alone}"


_FAR_OFF = {  # rows of data["quaternions"][:40] replaced by quaternions whose norms say no noise
    "one-norm-of-1e300": {7: [0.0, 0.0, 0.0, 1e300]},
    "squares-that-overflow-only-summed": {7: [1e154, 0.0, 0.0, 0.0], 8: [0.0, 1e154, 0.0, 0.0]},
    "a-norm-of-1e20": {7: [1e20, 0.0, 0.0, 0.0]},  # squares finite, the pooled sigma above any noise
    "a-norm-past-the-float-range": {7: [1e308, 1e308, 1e308, 1e308]},  # finite components, the norm inf
}
_POOLING = {
    "fit-quaternions": (lambda q: fit_quaternions(q, "ZYX"), "no component noise gives those"),
    "series-smooth-1": (lambda q: fit_series_quaternions(q, "ZYX", smooth=1), "no window holds two good quaternions"),
    "series-smooth-3": (lambda q: fit_series_quaternions(q, "ZYX", smooth=3), None),  # the windows' scatter
}


@pytest.mark.parametrize("call", list(_POOLING))
@pytest.mark.parametrize("case", list(_FAR_OFF))
def test_norms_too_far_off_to_pool_warn_of_nothing_and_end_as_the_numpy_path(data: dict[str, np.ndarray],
                                                                          case: str, call: str) -> None:
    """sigma=None pools the norms' squared deviations from 1: a norm of 1e300 made ``dev ** 2`` warn
    of an overflow (in dask's threads too, and in the numpy series path); neither path warns now,
    the one-shot fit refuses the norms, a smoothed series falls back to its windows' scatter."""
    q = data["quaternions"][:40].copy()
    for row, value in _FAR_OFF[case].items():
        q[row] = value
    run, refusal = _POOLING[call]
    outcomes = []
    for given in (q, _lazy(q, (13, 13, 14))):
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # global: dask's threads raise a warning too
            try:
                res = run(given)
                outcomes.append(res.compute())
            except ValueError as exc:
                outcomes.append(str(exc))
    eager, lazy = outcomes
    if refusal is not None:
        assert isinstance(eager, str) and refusal in eager, \
            f"[{case}] expected a refusal saying {refusal!r}, got {eager!r}"
        assert lazy == eager, f"[{case}] the dask path ended otherwise than numpy's: {lazy!r}, expected {eager!r}"
        return
    assert not isinstance(eager, str) and not isinstance(lazy, str), \
        f"[{case}] expected a fit, got {eager!r} / {lazy!r}"
    ok = eager.fit.status == "ok"
    assert np.isfinite(eager.fit.stderr[ok]).all(), f"[{case}] stderr from the windows' scatter expected finite"
    assert np.array_equal(lazy.angles, eager.angles, equal_nan=True), f"[{case}] the dask path's angles differ"
    assert np.array_equal(lazy.fit.stderr, eager.fit.stderr, equal_nan=True), f"[{case}] the dask path's stderr differs"


@pytest.mark.parametrize("lazy", [False, True], ids=["numpy", "dask"])
@pytest.mark.parametrize("call", ["fit-quaternions", "series-smooth-3"])
def test_a_quaternion_of_any_finite_size_is_its_rotation(data: dict[str, np.ndarray], call: str, lazy: bool) -> None:
    """A quaternion's size is not its rotation: rows scaled to 1e-300 and to components of 1.8e308
    (the norm past the float range) give the angles of their unit quaternions, and fit_quaternions'
    |q| - 1 residual says how far off they are (inf); a norm past the float range made the fit warn
    of an overflow and gave a smoothing window a zero quaternion in its place."""
    unit = data["quaternions"][:40] / np.linalg.norm(data["quaternions"][:40], axis=1, keepdims=True)
    q = unit.copy()
    q[7] *= 1e-300
    q[8] = np.copysign(np.finfo(float).max, q[8]) * np.abs(q[8]) / np.abs(q[8]).max()
    run = {"fit-quaternions": lambda x: fit_quaternions(x, "ZYX", sigma=1e-3),
           "series-smooth-3": lambda x: fit_series_quaternions(x, "ZYX", sigma=1e-3, smooth=3)}[call]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        got = run(_lazy(q, (13, 13, 14)) if lazy else q).compute()
    want = run(unit)
    g = got if call == "fit-quaternions" else got.fit
    w = want if call == "fit-quaternions" else want.fit
    assert np.allclose(g.angles, w.angles, rtol=0, atol=1e-14), (
        f"angles differ from the unit quaternions' by up to {np.abs(g.angles - w.angles).max():.3g} rad; "
        "expected at most 1e-14")
    if call == "fit-quaternions":  # a series fits its windows' unit averages: their residuals are ~0
        assert g.residual[8] == np.inf and abs(g.residual[7] - 1.0) < 1e-15, (
            f"expected the residuals |q| - 1 of rows 7 and 8 to be 1 and inf, got {g.residual[7:9]}")


def test_a_series_of_unit_quaternions_without_windows_asks_for_sigma(data: dict[str, np.ndarray]) -> None:
    unit = data["quaternions"] / np.linalg.norm(data["quaternions"], axis=1, keepdims=True)
    for given in (unit, _lazy(unit, CHUNKINGS["uneven"])):
        with pytest.raises(ValueError, match="no window holds two good quaternions"):
            fit_series_quaternions(given, "ZYX", smooth=1)


def test_fit_quaternions_refuses_unit_norms_and_bad_sigma_before_fitting(data: dict[str, np.ndarray]) -> None:
    unit = data["quaternions"][:50] / np.linalg.norm(data["quaternions"][:50], axis=1, keepdims=True)
    with pytest.raises(ValueError, match="normalised quaternions carry no noise estimate"):
        fit_quaternions(_lazy(unit, (10,) * 5), "ZYX")
    with pytest.raises(ValueError, match="sigma must be a positive finite number, got -1"):
        fit_quaternions(_lazy(data["quaternions"], (100,) * 6), "ZYX", sigma=-1.0)
    with pytest.raises(ValueError, match=r"quats: a dask array must have shape \(n, 4\)"):
        fit_quaternions(_lazy(data["angles"], (100,) * 6), "ZYX", sigma=1e-3)


def test_bad_rows_stay_per_row_statuses(data: dict[str, np.ndarray]) -> None:
    res = fit(_lazy(data["matrices"], (37,) * 16 + (8,)), "ZYX").compute(scheduler="threads")
    assert res.status[40] == "non-finite" and res.status[41] == "reflection (det <= 0)"
    assert (res.status == "ok").sum() == N - 2


def test_an_error_names_the_chunk_and_the_row_in_the_whole_array(data: dict[str, np.ndarray]) -> None:
    lazy = eulerlab.decompose(_lazy(data["matrices"], (30,) * 20), "ZYX", tol=0.01)  # invalid="raise"
    with pytest.raises(ValueError, match=r"in the dask chunk of rows 30\.\.59: matrix\[41\] is a reflection"):
        lazy.compute(scheduler="sync")


@pytest.mark.parametrize(("call", "message"), [
    (lambda x: eulerlab.compose(x.reshape(2, N // 2, 3), "ZYX"), r"shape \(n, 3\)"),
    (lambda x: eulerlab.compose(x.astype(bool), "ZYX"), "real numbers"),
], ids=["batch-not-on-axis-0", "boolean"])
def test_bad_dask_input_is_refused_before_any_work(data: dict[str, np.ndarray], call: Any, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        call(_lazy(data["angles"], (100,) * 6))


def test_a_worker_killed_mid_run_loses_nothing(client: Any, data: dict[str, np.ndarray]) -> None:
    """One worker process exits in the middle of a fit of 60 chunks: its tasks are rerun on the
    other (and the restarted) worker, and every row comes back equal to the numpy path."""
    big = np.concatenate([data["matrices"]] * 20)  # 12,000 rows
    lazy = fit(_lazy(big, (200,) * 60), "ZYX", loss="huber", sigma=1e-3)
    future = client.compute(lazy.angles)
    deadline = time.monotonic() + 60
    while not any(client.processing().values()) and time.monotonic() < deadline:
        time.sleep(0.05)
    victim = next(w for w, tasks in client.processing().items() if tasks)
    with contextlib.suppress(distributed.comm.CommClosedError):  # it dies before it can answer
        client.run(os._exit, 1, workers=[victim])  # the process exits at once, as a crashing adapter would
    got = future.result(timeout=300)
    # each row's fit is its own (test_dask_results_equal_the_numpy_path, fit-huber): the 600 rows' fit, 20 times
    want = np.tile(fit(data["matrices"], "ZYX", loss="huber", sigma=1e-3).angles, (20, 1))
    assert np.array_equal(got, want, equal_nan=True), "rows lost or changed when a worker died"
    assert victim not in client.scheduler_info()["workers"], "the worker was not killed: the test proves nothing"


# ---------------------------------------------------------------------------------------- the CLI
def _cli(argv: list[str]) -> tuple[int, str]:
    import io

    from rich.console import Console

    from eulerlab.cli import main

    buf = io.StringIO()
    code = main(argv, console=Console(file=buf, width=200))
    return code, buf.getvalue()


@pytest.fixture(scope="module")
def stores(tmp_path_factory: pytest.TempPathFactory, data: dict[str, np.ndarray]) -> dict[str, Any]:
    """The matrices as .npy, as a Zarr group (with timestamps) and as Parquet (4 row groups); the
    vectors as a Zarr group; the quaternions as .npy (a first time column), a Zarr group and Parquet."""
    import pyarrow as pa
    import pyarrow.parquet as pq
    import zarr

    tmp = tmp_path_factory.mktemp("stores")
    m, t = data["matrices"], np.arange(N) * 0.01
    np.save(tmp / "m.npy", m)
    group = zarr.open_group(str(tmp / "m.zarr"), mode="w")
    group.create_array("matrices", shape=m.shape, chunks=(128, 3, 3), dtype="f8")[:] = m
    group.create_array("timestamps", shape=(N,), chunks=(128,), dtype="f8")[:] = t
    cols = {"t": t, **{f"m{i}{j}": m[:, i, j] for i in range(3) for j in range(3)}}
    pq.write_table(pa.table(cols), str(tmp / "m.parquet"), row_group_size=150)
    vec = zarr.open_group(str(tmp / "v.zarr"), mode="w")
    vec.create_array("body", shape=data["body"].shape, chunks=(100, 3, 3), dtype="f8")[:] = data["body"]
    vec.create_array("reference", shape=data["body"].shape, chunks=(100, 3, 3), dtype="f8")[:] = data["reference"]
    q = data["quaternions"]
    np.save(tmp / "q.npy", np.column_stack([t, q]))
    quats = zarr.open_group(str(tmp / "q.zarr"), mode="w")
    quats.create_array("quaternions", shape=q.shape, chunks=(128, 4), dtype="f8")[:] = q
    quats.create_array("timestamps", shape=(N,), chunks=(128,), dtype="f8")[:] = t
    pq.write_table(pa.table({"time": t, **{c: q[:, i] for i, c in enumerate("wxyz")}}), str(tmp / "q.parquet"),
                   row_group_size=150)
    return {"dir": tmp, "t": t}


def _json_rows(path: Any) -> list[dict[str, Any]]:
    import json

    return [{k: v for k, v in row.items() if k != "line"} for row in json.loads(path.read_text())["rows"]]


@pytest.mark.parametrize("name", ["m.zarr", "m.parquet"])
def test_cli_reads_zarr_and_parquet_as_the_npy_file(stores: dict[str, Any], tmp_path: Any, name: str) -> None:
    code, out = _cli(["fit", str(stores["dir"] / "m.npy"), "--seq", "ZYX", "--json", str(tmp_path / "npy.json"),
                      "--table", "none"])
    assert code == 1, out  # rows 40 and 41 of the data are flagged
    code, out = _cli(["fit", str(stores["dir"] / name), "--seq", "ZYX", "--json", str(tmp_path / "lazy.json"),
                      "--table", "none"])
    assert code == 1, out  # rows 40 and 41 of the data are flagged
    assert "fitted with dask's threads; with timestamps" in out and "flagged 2" in out, out
    lazy, eager = _json_rows(tmp_path / "lazy.json"), _json_rows(tmp_path / "npy.json")
    assert [r["t"] for r in lazy] == stores["t"].tolist()
    assert [{k: v for k, v in r.items() if k != "t"} for r in lazy] == eager, f"{name}: rows differ from the .npy fit"


@pytest.mark.parametrize("name", ["q.zarr", "q.parquet", "q.npy-on-a-scheduler"])
def test_cli_reads_quaternions_from_zarr_parquet_and_a_scheduler_as_from_the_npy_file(
        client: Any, stores: dict[str, Any], tmp_path: Any, name: str) -> None:
    argv = ["--seq", "ZYX", "--layout", "wxyz", "--sigma", "1e-3", "--table", "none"]
    code, out = _cli(["fit", "--quaternions", str(stores["dir"] / "q.npy"), *argv, "--json", str(tmp_path / "e.json")])
    assert code == 1, out  # rows 60 and 61 are not fitted
    lazy = ["--quaternions", str(stores["dir"] / name)]
    if name.endswith("-on-a-scheduler"):
        lazy = ["--quaternions", str(stores["dir"] / "q.npy"), "--scheduler", client.scheduler.address]
    code, out = _cli(["fit", *lazy, *argv, "--json", str(tmp_path / "lazy.json")])
    assert code == 1, out
    where = f"fitted on {client.scheduler.address}" if "scheduler" in name else "fitted with dask's threads"
    assert f"read {N} quaternions from" in out and where in out and "with timestamps" in out, out
    assert "flagged 2" in out, out
    lazy_rows, eager = _json_rows(tmp_path / "lazy.json"), _json_rows(tmp_path / "e.json")
    assert [r["t"] for r in lazy_rows] == stores["t"].tolist(), f"{name}: the timestamps differ"
    assert lazy_rows == eager, f"{name}: rows differ from the .npy file's fit"


@pytest.mark.parametrize("out", ["r.zarr", "r.parquet"])
def test_cli_out_holds_every_row_as_fit_gives_it(stores: dict[str, Any], data: dict[str, np.ndarray], tmp_path: Any,
                                                 out: str) -> None:
    import pyarrow.parquet as pq
    import zarr

    code, text = _cli(["fit", str(stores["dir"] / "m.zarr"), "--seq", "ZYX", "--out", str(tmp_path / out),
                       "--table", "none"])
    assert code == 1, text  # rows 40 and 41 of the data are flagged
    want = fit(data["matrices"], "ZYX")
    if out.endswith(".zarr"):
        z = zarr.open_group(str(tmp_path / out), mode="r")
        angles, status, stamps = z["angles"][:], z["status"][:], z["timestamps"][:]
    else:
        table = pq.read_table(str(tmp_path / out))
        angles = np.column_stack([table[f"a{j}"].to_numpy() for j in (1, 2, 3)])
        status, stamps = np.array(table["status"].to_pylist()), table["t"].to_numpy()
    assert np.array_equal(angles, want.angles, equal_nan=True), f"{out}: angles differ from fit()"
    assert (status == want.status.astype(str)).all() and np.array_equal(stamps, stores["t"])
    assert not list(tmp_path.glob(".*tmp")), "a temporary output was left behind"


def test_cli_on_a_scheduler(client: Any, stores: dict[str, Any], tmp_path: Any) -> None:
    address = client.scheduler.address
    code, out = _cli(["fit", str(stores["dir"] / "m.npy"), "--seq", "ZYX", "--scheduler", address, "--json",
                      str(tmp_path / "d.json"), "--table", "none"])
    assert code == 1, out  # rows 40 and 41 of the data are flagged
    assert f"fitted on {address}" in out, out
    code, _ = _cli(["fit", str(stores["dir"] / "m.npy"), "--seq", "ZYX", "--json", str(tmp_path / "e.json"),
                    "--table", "none"])
    assert _json_rows(tmp_path / "d.json") == _json_rows(tmp_path / "e.json")


def test_cli_vectors_from_zarr(stores: dict[str, Any], data: dict[str, np.ndarray], tmp_path: Any) -> None:
    code, out = _cli(["fit", "--vectors", str(stores["dir"] / "v.zarr"), "--seq", "ZYX", "--weights", "1,0.5,2",
                      "--out", str(tmp_path / "v.parquet"), "--table", "none"])
    assert code == 1, out  # row 50 of the vectors is flagged
    import pyarrow.parquet as pq

    table = pq.read_table(str(tmp_path / "v.parquet"))
    want = fit_vectors(data["body"], data["reference"], "ZYX", weights=[1.0, 0.5, 2.0])
    assert np.array_equal(table["a2"].to_numpy(), want.angles[:, 1], equal_nan=True)


@pytest.mark.parametrize(("argv", "message"), [
    (["fit", "EMPTY", "--seq", "ZYX"], "needs a 'matrices' array"),
    (["fit", "MZARR", "--seq", "ZYX", "--out", "r.hdf5"], "expected a path ending in .zarr or .parquet"),
    (["fit", "MNPY", "--seq", "ZYX", "--scheduler", "tcp://127.0.0.1:9"], "no dask scheduler answers there"),
    (["fit", "--quaternions", "MZARR", "--layout", "xyzw", "--seq", "ZYX"], "needs a 'quaternions' array"),
    (["fit", "--quaternions", "QZARR", "--seq", "ZYX"], "--quaternions FILE needs --layout wxyz or xyzw"),
    (["fit", "--quaternions", "MPARQUET", "--layout", "wxyz", "--seq", "ZYX"],
     "expected 4 columns (a quaternion), or 5 with a first time column"),
], ids=["group-without-matrices", "bad-out", "no-scheduler", "group-without-quaternions", "quaternions-without-layout",
        "parquet-of-matrices-as-quaternions"])
def test_cli_store_errors_are_one_line(stores: dict[str, Any], tmp_path: Any, capsys: pytest.CaptureFixture[str],
                                       argv: list[str], message: str) -> None:
    import zarr

    zarr.open_group(str(tmp_path / "empty.zarr"), mode="w").create_array("x", shape=(3,), dtype="f8")
    paths = {"EMPTY": str(tmp_path / "empty.zarr"), "MZARR": str(stores["dir"] / "m.zarr"),
             "MNPY": str(stores["dir"] / "m.npy"), "QZARR": str(stores["dir"] / "q.zarr"),
             "MPARQUET": str(stores["dir"] / "m.parquet")}
    code, out = _cli([paths.get(a, a) for a in argv])
    text = out + capsys.readouterr().err
    assert code != 0 and message in text, f"expected {message!r}, got {text!r}"


# ------------------------------------------------------------------------- the matrix on the cluster
def _die_first(marker: str, name: str, seq: str, options: Any) -> Any:
    """The real cell, except that the ("pyglm", "xyz") cell's worker process exits the first time
    (``marker`` absent; "always": every time)."""
    from pathlib import Path

    from eulerlab.conformance import _matrix as matrix_module

    if (name, seq) == ("pyglm", "xyz") and (marker == "always" or not Path(marker).exists()):
        if marker != "always":
            Path(marker).write_text("died once")
        os._exit(3)
    return matrix_module._run_cell(name, seq, options)


@pytest.mark.parametrize("names", [
    pytest.param(["pyglm", "numpy-quaternion"], id="2-cells"),  # one scalar and one batched adapter
    pytest.param(None, id="49-cells", marks=pytest.mark.slow),  # tests/test_matrix_parallel.py's NAMES
])
def test_matrix_on_the_cluster_finds_what_the_serial_run_finds(client: Any, names: list[str] | None) -> None:
    from eulerlab.conformance._matrix import run_matrix
    from tests.test_matrix_parallel import NAMES, SMALL, _rows, _timeless_markdown, serial_matrix

    names = names or NAMES
    serial = serial_matrix(tuple(names))  # the run tests/test_matrix_parallel.py compares with, once a session
    seen: list[int] = []
    on_cluster = run_matrix(names, SMALL, client=client, progress=lambda text, done, total: seen.append(done))
    assert list(on_cluster.reports) == names and not on_cluster.failed_cells, (on_cluster.failed_cells,)
    for name in names:
        assert _rows(serial.reports[name]) == _rows(on_cluster.reports[name]), f"{name}: findings differ"
    assert _timeless_markdown(serial) == _timeless_markdown(on_cluster)
    assert seen == list(range(1, len(seen) + 1)) and len(seen) == sum(len(r.seqs) for r in serial.reports.values())


def test_the_matrix_command_runs_its_cells_on_the_scheduler_it_is_given(client: Any, tmp_path: Any) -> None:
    """``eulerlab matrix --scheduler ADDRESS``: the CLI connects to the scheduler itself and every
    cell (a scalar and a batched adapter) comes back from the cluster's workers."""
    from eulerlab.properties import default_seqs
    from eulerlab.targets import load_target
    from tests.test_matrix_parallel import QUICK_NAMES

    out = tmp_path / "m.json"
    # in a process of its own, as a user runs it: this one has the fixture's client as its default
    run = subprocess.run([str(Path(sys.executable).parent / "eulerlab"), "matrix", "--scheduler",
                          client.scheduler.address, "--only", *QUICK_NAMES, "--samples", "60", "--budget", "0.5",
                          "--no-examples", "--json", str(out)], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, f"expected exit 0, got {run.returncode}:\n{run.stdout}\n{run.stderr}"
    doc = json.loads(out.read_text())
    assert list(doc["libraries"]) == QUICK_NAMES and not doc["failed_cells"], (list(doc["libraries"]),
                                                                               doc["failed_cells"])
    for name in QUICK_NAMES:
        want = set(default_seqs(load_target(name)))
        got = {r["seq"] for r in doc["libraries"][name]["properties"]}
        assert got == want, f"{name}: expected a cell per convention ({sorted(want)}), got {sorted(got)}"


@pytest.mark.parametrize("once", [True, False], ids=["dies-once", "dies-every-time"])
def test_matrix_survives_a_worker_that_dies(client: Any, monkeypatch: pytest.MonkeyPatch, tmp_path: Any,
                                            once: bool) -> None:
    """The dying cell's worker exits; the scheduler reruns the task on a worker (the nanny restarts
    the dead one): dying once costs nothing, dying every time costs that cell only."""
    import functools

    import cloudpickle

    from eulerlab.conformance import _matrix as matrix_module
    from tests.test_matrix_parallel import DYING_OPTIONS

    cloudpickle.register_pickle_by_value(sys.modules[__name__])  # the workers cannot import this test module
    marker = str(tmp_path / "marker") if once else "always"
    monkeypatch.setattr(matrix_module, "_run_cell", functools.partial(_die_first, marker))
    names = ["pyglm", "numpy-quaternion"]
    # a cluster set to close a lost worker's nanny at once: the run keeps the nannies all the same
    # (while it runs, LOST_WORKER_TIMEOUT), or the assertion on two workers at the end fails
    with dask.config.set({"distributed.deploy.lost-worker-timeout": "0s"}):
        m = matrix_module.run_matrix(names, DYING_OPTIONS, client=client)
    assert m.reports["numpy-quaternion"].results, "the other adapter's cells must come back"
    if once:
        assert (tmp_path / "marker").exists(), "the cell was expected to kill its worker once"
        assert not m.failed_cells and {r.seq for r in m.reports["pyglm"].results} == {"xyz"}, m.failed_cells
    else:
        reason = m.failed_cells["pyglm"]["xyz"]
        assert "killed the workers it ran on" in reason, reason
    deadline = time.monotonic() + 60
    while len(client.scheduler_info()["workers"]) < 2 and time.monotonic() < deadline:  # the nannies restart them
        time.sleep(0.2)
    assert len(client.scheduler_info()["workers"]) == 2, "the nannies should have restarted the dead workers"


def test_a_cluster_without_workers_fails_the_cells_instead_of_hanging() -> None:
    """Every worker gone and none restarted (a cluster scaled to 0, nannies that gave up): the cells
    still waiting fail, saying why, once the cluster has had no worker for ``no_workers_for`` s."""
    from eulerlab.conformance._cells import CellFailure
    from eulerlab.conformance._distributed import DaskPool
    from eulerlab.conformance._matrix import _Job

    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None,
                                  silence_logs=40) as cluster, distributed.Client(cluster) as c:
        cluster.scale(0)
        deadline = time.monotonic() + 30
        while c.scheduler_info()["workers"] and time.monotonic() < deadline:
            time.sleep(0.1)
        assert not c.scheduler_info()["workers"], "the cluster should have no worker left"
        got: dict[tuple[str, str], object] = {}
        t0 = time.monotonic()
        DaskPool(c, [], no_workers_for=1.0).run([_Job(key=("scipy", s), fn=abs, args=(-1,)) for s in ("ZYX", "XYZ")],
                                                lambda job, result: got.__setitem__(job.key, result))
        assert time.monotonic() - t0 < 20, "it should give up about a second after the last worker left"
    assert set(got) == {("scipy", "ZYX"), ("scipy", "XYZ")}, got
    for key, result in got.items():
        assert isinstance(result, CellFailure) and "no worker left for 1 s" in result.reason, (key, result)
