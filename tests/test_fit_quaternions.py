"""fit_quaternions (issue 24): the result fit gives for the same rotation, either sign and either
layout, rows that are not quaternions flagged without losing the batch, and bad arguments named.
Its statistics against the Cramér–Rao bound are fitting/test_quaternion_crb.py's study."""

from __future__ import annotations

import io
import json
import math
import os
import re
import subprocess
import sys
import threading
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from rich.console import Console

import eulerlab
from eulerlab.cli import main
from eulerlab.fitting import fit, fit_quaternions

ANGLES = np.array([[0.3, 1.2, -0.5], [-2.0, -0.4, 2.9], [0.7, math.pi / 2, -1.1], [1.0, 0.0, 0.5]])


@pytest.mark.parametrize("seq", ["ZYX", "xyz", "ZXZ", "yxy"])
@pytest.mark.parametrize("layout", ["wxyz", "xyzw"])
def test_the_angles_and_errors_are_fit_s_for_the_same_rotation(seq: str, layout: str) -> None:
    angles = ANGLES.copy()
    if seq[0].lower() == seq[2].lower():  # proper Euler: the middle angle in [0, pi]
        angles[:, 1] = np.abs(angles[:, 1])
    q = eulerlab.compose_quaternion(angles, seq, scalar_first=layout == "wxyz")
    got = fit_quaternions(-q, seq, layout=layout, sigma=1e-3)  # the other sign: the same rotation
    # fit's errors for the same rotation: its entry noise sigma_m with sigma_m^2 / 2 = 4 sigma^2
    ref = fit(eulerlab.compose(angles, seq), seq, sigma=math.sqrt(8) * 1e-3)
    # at the lock (row 2) one rounding of the rotation moves the split of a1 and a3: the combination is fixed
    away = [0, 1, 3]
    assert np.allclose(got.angles[away], ref.angles[away], atol=1e-12), f"angles {got.angles} vs fit's {ref.angles}"
    assert np.allclose(got.rotation, ref.rotation, atol=1e-15), "the same rotation"
    assert np.allclose(got.combination, ref.combination, atol=1e-12), (got.combination, ref.combination)
    assert np.allclose(got.stderr, ref.stderr, rtol=1e-9, equal_nan=True), f"stderr {got.stderr} vs {ref.stderr}"
    assert np.array_equal(got.locked, ref.locked) and np.allclose(got.sigma, 1e-3), (got.locked, got.sigma)
    assert np.allclose(got.cov_tangent, 4e-6 * np.eye(3)), "the tangent covariance is 4 sigma^2 I"


def test_a_bad_row_is_flagged_and_the_rest_fitted() -> None:
    q = eulerlab.compose_quaternion(ANGLES, "ZYX", scalar_first=True)
    batch = np.concatenate([q[:2], [[0.0, 0.0, 0.0, 0.0], [np.nan, 1.0, 0.0, 0.0]], q[2:]])
    kept = batch.copy()
    res = fit_quaternions(batch, "ZYX", sigma=1e-3)
    assert res.status.tolist() == ["ok", "ok", "zero (no rotation)", "non-finite", "ok", "ok"], res.status
    assert np.isnan(res.angles[2:4]).all() and np.isfinite(res.angles[[0, 1, 4, 5]]).all(), res.angles
    assert np.array_equal(batch, kept, equal_nan=True), "the input must not be modified"


def test_a_batch_with_no_row_to_fit_reports_each_row_and_needs_no_sigma() -> None:
    """Nothing to fit, so no noise to estimate: every row's reason, sigma NaN (it used to raise
    "the norms are unit" for a batch of NaN and zero quaternions, which have no norm to speak of)."""
    res = fit_quaternions([[np.nan, 0.0, 0.0, 1.0], [0.0, 0.0, 0.0, 0.0]], "ZYX")
    assert res.status.tolist() == ["non-finite", "zero (no rotation)"], res.status
    assert np.isnan(res.angles).all() and np.isnan(res.sigma).all(), (res.angles, res.sigma)


def test_one_quaternion_gives_one_result() -> None:
    q = eulerlab.compose_quaternion([0.3, 1.2, -0.5], "ZYX", scalar_first=True)
    res = fit_quaternions(2.5 * q, "ZYX", sigma=1e-3)  # any norm: normalised
    assert res.angles.shape == (3,) and np.allclose(res.angles, [0.3, 1.2, -0.5]), res.angles
    assert math.isclose(float(res.residual), 1.5), f"residual | |q| - 1 | = 1.5, got {res.residual}"


def test_sigma_from_the_norms_and_from_weights() -> None:
    rng = np.random.default_rng(4)
    q = eulerlab.compose_quaternion(ANGLES[:1], "ZYX", scalar_first=True) + 2e-3 * rng.standard_normal((20000, 4))
    est = fit_quaternions(q, "ZYX")
    assert abs(float(est.sigma[0]) / 2e-3 - 1) < 0.03, f"pooled sigma {est.sigma[0]}, expected 2e-3 +- 3%"
    weighted = fit_quaternions(q[:2], "ZYX", sigma=1e-3, weights=[1.0, 4.0])
    assert np.allclose(weighted.sigma, [1e-3, 5e-4]), f"sigma_i = sigma / sqrt(w_i), got {weighted.sigma}"


@pytest.mark.parametrize("call, expected", [
    (lambda: fit_quaternions([1.0, 0.0, 0.0], "ZYX", sigma=1e-3),
     "quats must have shape (4,) or (n, 4), got shape (3,)"),
    (lambda: fit_quaternions([1.0, 0.0, 0.0, 0.0], "ZYX", layout="wzyx", sigma=1e-3),
     "layout must be one of ('wxyz', 'xyzw'), got 'wzyx'"),
    (lambda: fit_quaternions([1.0, 0.0, 0.0, 0.0], "XY", sigma=1e-3), "'XY' has 2 axes"),
    (lambda: fit_quaternions([1.0, 0.0, 0.0, 0.0], "ZYX"), "normalised quaternions carry no noise estimate"),
    (lambda: fit_quaternions([1.0, 0.0, 0.0, 0.0], "ZYX", sigma=-1.0), "sigma must be"),
    (lambda: fit_quaternions(["a", "b", "c", "d"], "ZYX", sigma=1e-3), "quats"),
], ids=["three-components", "bad-layout", "two-axes", "unit-without-sigma", "negative-sigma", "strings"])
def test_bad_arguments_are_named(call: object, expected: str) -> None:
    with pytest.raises(ValueError, match=re.escape(expected)):
        call()  # type: ignore[operator]


# -- eulerlab fit --quaternions ------------------------------------------------------------------------

def _series(n: int = 60) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(t, truth angles, noisy (w, x, y, z) quaternions) through the lock at t = 1."""
    rng = np.random.default_rng(2)
    t = np.linspace(0.0, 2.0, n)
    truth = np.column_stack([0.3 + 0.2 * t, np.pi / 2 - 0.5 * np.abs(t - 1), -0.2 + 0.1 * t])
    q = eulerlab.compose_quaternion(truth, "ZYX", scalar_first=True) + 1e-4 * rng.standard_normal((n, 4))
    return t, truth, q


def _write(path: Path, t: np.ndarray, q: np.ndarray) -> None:
    if path.suffix == ".npy":
        np.save(path, q)
    elif path.suffix == ".json":
        path.write_text(json.dumps({"quaternions": q.tolist(), "timestamps": t.tolist()}))
    else:
        np.savetxt(path, np.column_stack([t, q]), delimiter=",", header="t,w,x,y,z", comments="")


@pytest.mark.parametrize("suffix", [".csv", ".npy", ".json"])
@pytest.mark.parametrize("layout", ["wxyz", "xyzw"])
def test_the_command_fits_quaternion_files(tmp_path: Path, suffix: str, layout: str) -> None:
    t, truth, q = _series()
    stored = q if layout == "wxyz" else q[:, [1, 2, 3, 0]]
    path = tmp_path / f"q{suffix}"
    _write(path, t, stored)
    out = io.StringIO()
    code = main(["fit", "--quaternions", str(path), "--layout", layout, "--seq", "ZYX", "--sigma", "1e-4",
                 "--json", str(tmp_path / "fit.json")], console=Console(file=out, width=200))
    assert code == 0, f"exit {code}:\n{out.getvalue()}"
    data = json.loads((tmp_path / "fit.json").read_text())
    assert data["kind"] == "quaternions" and len(data["rows"]) == len(t), (data["kind"], len(data["rows"]))
    got, err = np.array([r["angles"] for r in data["rows"]]), np.array([r["stderr"] for r in data["rows"]])
    off = np.abs(eulerlab.ambiguity.wrap(got - truth))
    away = np.abs(truth[:, 1] - np.pi / 2) > 0.3  # nearer the lock only a2 and the combination are fixed
    assert np.all(off[away] < 5 * err[away]), f"the fit is off by more than 5 standard errors: {off[away].max()}"
    if suffix != ".npy":  # CSV's first column and JSON's timestamps are the times
        assert np.allclose([r["t"] for r in data["rows"]], t), "the timestamps are kept"
    title = " ".join(out.getvalue().split())  # the title wraps where the path is long
    assert f"eulerlab fit --quaternions {path} --seq ZYX" in title, f"the title should name the input:\n{title}"


@pytest.mark.parametrize("fmt", ["csv", "json"])
def test_the_command_reads_quaternions_from_standard_input_as_from_the_file(tmp_path: Path, fmt: str) -> None:
    t, _, q = _series()
    path = tmp_path / f"q.{fmt}"
    _write(path, t, q)
    argv = ["--layout", "wxyz", "--seq", "ZYX", "--sigma", "1e-4", "--json", "-"]
    from_file = subprocess.run([sys.executable, "-m", "eulerlab.cli", "fit", "--quaternions", str(path), *argv],
                               capture_output=True, text=True, timeout=300)
    piped = subprocess.run([sys.executable, "-m", "eulerlab.cli", "fit", "--quaternions", "-", "--format", fmt, *argv],
                           input=path.read_text(), capture_output=True, text=True, timeout=300)
    assert piped.returncode == from_file.returncode == 0, (piped.stderr, from_file.stderr)
    assert f"read {len(t)} quaternions of " in piped.stderr and "from standard input" in piped.stderr, piped.stderr
    got, want = json.loads(piped.stdout), json.loads(from_file.stdout)
    assert got["file"] == "-" and got["rows"] == want["rows"], "standard input should give the file's rows"


@pytest.mark.parametrize("extra, expected", [
    ([], "--quaternions FILE needs --layout wxyz or xyzw"),
    (["--layout", "wxyz", "--loss", "huber"], "--loss huber is for matrices and vectors"),
    (["--layout", "wxyz", "--vectors", "v.csv"], "not both --vectors and --quaternions"),
    (["--layout", "wxyz", "--format", "csv"], "--format csv is for --quaternions - (standard input); the format of"),
], ids=["no-layout", "robust-loss", "with-vectors", "format-of-a-file"])
def test_the_command_s_quaternion_mistakes_are_usage_errors(tmp_path: Path, extra: list[str], expected: str,
                                                            capsys: pytest.CaptureFixture[str]) -> None:
    t, _, q = _series()
    _write(tmp_path / "q.csv", t, q)
    code = main(["fit", "--quaternions", str(tmp_path / "q.csv"), "--seq", "ZYX", *extra])
    said = capsys.readouterr().err
    assert code == 2 and expected in said, f"exit {code}, expected {expected!r} in {said!r}"


@pytest.mark.parametrize("chunk", [1, 7, 10_000], ids=["rows-of-one", "uneven-chunks", "one-chunk"])
@pytest.mark.parametrize("suffix", [".csv", ".npy", ".json"])
def test_the_streamed_reader_gives_the_whole_file_s_rows(tmp_path: Path, suffix: str, chunk: int) -> None:
    """QuaternionReader (what `eulerlab fit --quaternions` streams) against read_quaternions (the
    file read whole): the same rows, times, lines and account, in chunks of ``chunk`` rows."""
    from eulerlab.io import QuaternionReader, read_quaternions

    t, _, q = _series(40)
    path = tmp_path / f"q{suffix}"
    _write(path, t, q)
    whole = read_quaternions(path)
    reader = QuaternionReader(path, chunk=chunk)
    blocks = list(reader)
    assert [b.size for b in blocks[:-1]] == [chunk] * (len(blocks) - 1) and 0 < blocks[-1].size <= chunk, (
        f"expected chunks of {chunk} rows, got {[b.size for b in blocks]}")
    assert [b.start for b in blocks] == list(range(0, len(t), chunk)), [b.start for b in blocks]
    got = np.concatenate([b.quaternions for b in blocks])
    assert np.array_equal(got, whole.quaternions), "the streamed rows differ from the file's"
    for name in ("timestamps", "lines"):
        parts = [getattr(b, name) for b in blocks]
        want = getattr(whole, name)
        assert (want is None and all(x is None for x in parts)) or np.array_equal(np.concatenate(parts), want), (
            f"the streamed {name} differ from the file's: {parts[:2]} ... against {want}")
    assert blocks[-1].done == blocks[-1].total, "the last chunk should complete the progress"
    assert reader.describe() == whole.describe(), (reader.describe(), whole.describe())
    assert reader.row_count() == (None if suffix == ".csv" else len(t)), reader.row_count()


@pytest.mark.parametrize("name, options, expected", [
    ("missing.csv", {"kind": "csv"}, "no such file: '{path}'; expected a csv stream of quaternions"),
    ("q.csv", {"kind": "npy"}, "'npy' cannot be read as a stream; expected one of csv, json"),
    ("folder", {}, "is a folder; expected a .npy, .csv or .json file of quaternions"),
    ("q.parquet.gz", {}, "unknown file type '.gz'; expected .npy, .csv or .json"),
    ("q.csv", {"chunk": 0}, "chunk must be a positive number of rows, got 0"),
], ids=["missing-stream", "npy-stream", "folder", "unknown-suffix", "chunk-0"])
def test_the_streamed_reader_refuses_before_reading(tmp_path: Path, name: str, options: dict[str, Any],
                                                   expected: str) -> None:
    from eulerlab.io import QuaternionReader

    (tmp_path / "folder").mkdir()
    (tmp_path / "q.csv").write_text("1,0,0,0\n")
    (tmp_path / "q.parquet.gz").write_bytes(b"")
    path = tmp_path / name
    with pytest.raises(ValueError) as caught:
        QuaternionReader(path, **options)
    message = str(caught.value)
    assert expected.format(path=path) in message, f"expected {expected.format(path=path)!r} in {message!r}"


def test_the_streamed_reader_hands_out_a_chunk_before_the_pipe_is_written_to_its_end(tmp_path: Path) -> None:
    """A CSV stream is fitted as it comes: the first chunk is out while the writer still waits to
    write the rest (a reader that read the whole stream first would see it only after the timeout)."""
    from eulerlab.io import QuaternionReader

    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    line = b"0.5,0.5,0.5,0.5\n"
    first = line * ((2 << 20) // len(line))  # 2 MiB: past the reader's first block of bytes
    chunk_seen = threading.Event()
    finished_early: list[bool] = []

    def write() -> None:
        with open(fifo, "wb") as fh:
            fh.write(first)
            fh.flush()
            finished_early.append(not chunk_seen.wait(30))
            fh.write(line * 10)

    writer = threading.Thread(target=write)
    writer.start()
    rows = 0
    for block in QuaternionReader(fifo, chunk=1000, kind="csv"):
        chunk_seen.set()
        rows += block.size
    writer.join(60)
    assert finished_early == [False], "the first chunk should come out before the stream ends"
    assert rows == len(first) // len(line) + 10, f"read {rows} rows, expected every row of the stream"


def test_a_bad_quaternion_file_names_the_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "q.csv").write_text("1,0,0,0\n1,0,zero,0\n")
    code = main(["fit", "--quaternions", str(tmp_path / "q.csv"), "--layout", "wxyz", "--seq", "ZYX"])
    said = capsys.readouterr().err
    assert code == 2 and "line 2" in said and "zero" in said, said


# -- fit_series_quaternions ------------------------------------------------------------------------------

def test_a_series_is_continuous_through_the_lock_whatever_the_signs() -> None:
    from eulerlab.fitting import fit_series, fit_series_quaternions

    t, truth, q = _series(201)  # t = 1, the lock, is a sample
    flipped = q * np.where(np.random.default_rng(3).random(len(q)) < 0.5, -1.0, 1.0)[:, None]
    got = fit_series_quaternions(flipped, "ZYX", sigma=1e-4, timestamps=t)
    steps = np.abs(np.diff(got.angles, axis=0))
    assert steps.max() < 0.2, f"a jump of {steps.max():.3g} rad between samples 0.01 s apart"
    assert got.near_lock.any() and np.array_equal(got.timestamps, t), "samples at the lock are flagged"
    same = fit_series(eulerlab.quaternion_to_matrix(q, scalar_first=True), "ZYX", sigma=math.sqrt(8) * 1e-4)
    assert np.allclose(got.angles, same.angles, atol=1e-9), "as fit_series of the same rotations' matrices"


def test_smoothing_averages_a_window_and_its_errors_say_so() -> None:
    from eulerlab.fitting import fit_series_quaternions

    rng = np.random.default_rng(6)
    truth = np.array([0.4, 0.9, -1.3])
    q = eulerlab.compose_quaternion(np.tile(truth, (3000, 1)), "ZYX", scalar_first=True)
    noisy = q + 1e-3 * rng.standard_normal(q.shape)
    unit = noisy / np.linalg.norm(noisy, axis=1, keepdims=True)  # normalised: sigma from the windows' scatter
    raw = fit_series_quaternions(noisy, "ZYX", sigma=1e-3)
    smooth = fit_series_quaternions(unit, "ZYX", smooth=9)
    inner = slice(10, -10)  # whole windows only
    spread = np.std(smooth.angles[inner] - truth, axis=0)
    reported = smooth.fit.stderr[inner].mean(axis=0)
    raw_spread = np.std(raw.angles - truth, axis=0)
    # neighbouring windows share samples: the spread is a window's, sigma / sqrt(9) (Markley's average)
    assert np.allclose(spread, raw_spread / 3, rtol=0.1), f"spread {spread}, expected {raw_spread / 3} (1/3 of raw)"
    assert np.allclose(reported, spread, rtol=0.1), f"reported {reported} against the spread {spread}"


def test_a_bad_sample_keeps_its_reason_and_stays_out_of_its_neighbours_windows() -> None:
    from eulerlab.fitting import fit_series_quaternions

    _, _, q = _series(30)
    bad = q.copy()
    bad[10] = np.nan
    bad[11] = 0.0
    got = fit_series_quaternions(bad, "ZYX", sigma=1e-4, smooth=5)
    assert got.fit.status[10] == "non-finite" and got.fit.status[11] == "zero (no rotation)", got.fit.status[8:14]
    assert np.isnan(got.angles[10:12]).all() and np.isfinite(got.angles[[9, 12]]).all(), got.angles[8:14]
    clean = fit_series_quaternions(np.delete(q, [10, 11], axis=0), "ZYX", sigma=1e-4, smooth=5)
    assert np.isfinite(clean.angles).all()


# -- posterior_quaternions -------------------------------------------------------------------------------

def test_the_posterior_of_quaternions_is_the_matrix_fisher_one_of_their_mean_rotation() -> None:
    from eulerlab.fitting import posterior, posterior_quaternions

    q = eulerlab.compose_quaternion([0.4, 0.9, -0.7], "ZYX", scalar_first=True)
    noisy = q + 3e-3 * np.random.default_rng(8).standard_normal((6, 4))
    flipped = noisy * np.array([1, -1, 1, -1, -1, 1])[:, None]  # either sign is one rotation
    got = posterior_quaternions(flipped, "ZYX", sigma=3e-3, method="exact", n_samples=3000, seed=4)
    mean = eulerlab.quaternion_to_matrix(noisy, scalar_first=True).mean(axis=0)
    ref = posterior(mean, "ZYX", sigma=math.sqrt(8) * 3e-3 / math.sqrt(6), method="exact", n_samples=3000, seed=4)
    assert np.array_equal(got.samples, ref.samples), "the same posterior, drawn with the same seed"
    # and its width is what fit_quaternions reports for one quaternion, over sqrt(6) for six
    one = fit_quaternions(noisy[0], "ZYX", sigma=3e-3)
    width = got.samples.std(axis=0)
    assert np.allclose(width, one.stderr / math.sqrt(6), rtol=0.1), f"widths {width} vs {one.stderr / math.sqrt(6)}"


@pytest.mark.parametrize("call, expected", [
    (lambda f: f([0.0, 0.0, 0.0, 0.0], "ZYX", sigma=1e-3), "quats[0] is zero (no rotation)"),
    (lambda f: f([1.0, 0.0, 0.0, 0.0], "ZYX", sigma=1e-3, layout="wzxy"), "layout must be one of"),
    (lambda f: f([1.0, 0.0, 0.0, 0.0], "ZYX", sigma=0.0), "sigma"),
    (lambda f: f([[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]], "ZYX", sigma=1e-3), "far from"),
], ids=["zero", "layout", "sigma", "two-rotations"])
def test_a_bad_posterior_argument_is_named(call: Any, expected: str) -> None:
    from eulerlab.fitting import posterior_quaternions

    with pytest.raises(ValueError, match=re.escape(expected)):
        call(posterior_quaternions)
