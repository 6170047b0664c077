"""Fault injection against the isolated worker itself: targets that write on eulerlab's channel
(garbage, a pickle, a forged frame, an absurd length, a truncated frame), flood stderr, leave
processes behind (setsid, double fork), and a check interrupted by SIGTERM. Whatever the target
does, eulerlab never crashes, never unpickles, keeps only a bounded stderr tail, and leaves no
process or temporary file behind. Real worker processes throughout, no mocks."""

from __future__ import annotations

import contextlib
import hmac
import os
import signal
import struct
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Iterator
from hashlib import sha256
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from eulerlab.properties import load_target
from eulerlab.targets._frames import MAX_FRAME_BYTES, TO_PARENT, BadFrame, Channel, FrameReader, encode
from tests._runs import alive, check_report, children_of

FAULTY = Path(__file__).parent / "faulty"
ROOT = Path(__file__).parent.parent
ROWS = np.stack([np.eye(3), np.full((3, 3), np.nan), np.eye(3)])  # the middle row triggers the faults

# (target, what the failure of the NaN row must say beyond "wrote on eulerlab's channel")
CHANNEL_FAULTS = [
    ("channel_garbage", "bad magic"),
    ("channel_pickle", "bad magic"),
    ("channel_forged", "the MAC does not match"),
    ("channel_huge", f"the limit is {MAX_FRAME_BYTES}"),
    ("channel_truncated", "truncated"),
]


def _pids(path: Path) -> list[int]:
    return [int(x) for x in path.read_text().split()] if path.exists() else []


@pytest.fixture
def marker(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """The file channel_pickle's payload would create if anything unpickled it."""
    path = tmp_path / "unpickled-marker"
    monkeypatch.setenv("EULERLAB_TEST_MARKER", str(path))
    return path


# -- the codec ---------------------------------------------------------------------------------


VALUES = [
    ("none", None), ("bool", True), ("int", -(2**62)), ("float", 2.5), ("nan", float("nan")), ("str", "é\udcff"),
    ("nested", [1, (2.0, "x"), {"k": [None, False]}]), ("empty-tuple", ()),
    ("float64-batch", np.random.default_rng(0).standard_normal((1000, 3, 3))),
    ("float32", np.arange(6, dtype=np.float32).reshape(2, 3)), ("big-endian", np.arange(3, dtype=">i4")),
    ("zero-rows", np.zeros((0, 3))), ("zero-d", np.array(1.5)), ("bool-array", np.array([True, False])),
    ("strings", np.array(["ab", "c"])), ("fortran", np.asfortranarray(np.arange(6.0).reshape(2, 3))),
    ("numpy-scalar", np.float32(0.25)), ("numpy-int", np.int64(-3)),
]


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, np.ndarray | np.generic):
        return (type(a) is type(b) and a.dtype == b.dtype and np.shape(a) == np.shape(b)
                and bool(np.array_equal(a, b, equal_nan=a.dtype.kind in "fc")))
    if isinstance(a, list | tuple):
        return type(a) is type(b) and len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    if isinstance(a, dict):
        return type(b) is dict and list(a) == list(b) and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, float) and a != a:
        return isinstance(b, float) and b != b
    return type(a) is type(b) and a == b


@contextlib.contextmanager
def _pipe_pair(mac_body: bool) -> Iterator[tuple[Channel, Channel, int, int]]:
    """(sender in the worker, receiver in eulerlab, read end, write end) of one pipe."""
    r, w = os.pipe()
    key = os.urandom(32)
    try:
        sender = Channel(key, -1, w, parent=False, mac_body=mac_body)
        yield sender, Channel(key, r, -1, parent=True, mac_body=mac_body), r, w
    finally:
        os.close(r)
        os.close(w)


def _through(value: Any, mac_body: bool) -> Any:
    with _pipe_pair(mac_body) as (sender, receiver, _, _):
        thread = threading.Thread(target=sender.send, args=(value,))  # a big value fills the pipe
        thread.start()
        got = receiver.recv()
        thread.join()
        return got


@pytest.mark.parametrize("mac_body", [False, True], ids=["crc-body", "mac-body"])
@pytest.mark.parametrize("name, value", VALUES, ids=[v[0] for v in VALUES])
def test_the_protocols_values_cross_the_channel_unchanged(name: str, value: Any, mac_body: bool) -> None:
    got = _through(value, mac_body)
    assert _same(value, got), f"{name}: sent {value!r:.200}, received {got!r:.200}"
    if isinstance(got, np.ndarray) and got.size:
        assert got.flags.writeable, f"{name}: a received array must be writable (the caller may modify it)"


@pytest.mark.parametrize("value, text", [(object(), "cannot send object"), (np.array([None]), "dtype object"),
                                         ({1: 2}, "only string keys"), ({"a"}, "cannot send set")],
                         ids=["object", "object-array", "int-key", "set"])
def test_values_outside_the_protocol_are_refused_when_sent(value: Any, text: str) -> None:
    with pytest.raises(ValueError) as info:
        encode(value)
    assert text in str(info.value), f"the refusal should say {text!r}, got {str(info.value)!r}"


def _frame(key: bytes, header: bytes, body: bytes = b"", seq: int = 0) -> bytes:
    """A frame as the worker would write it (MAC over all of it), from raw header and body bytes."""
    prefix = struct.pack("<4sIQQII", TO_PARENT, len(header), len(body), seq, 0, 0)
    return prefix + header + body + hmac.new(key, prefix + header + body, sha256).digest()


def _read(data: bytes, key: bytes, mac_body: bool = True) -> Any:
    r, w = os.pipe()
    try:
        reader = FrameReader(key, TO_PARENT, mac_body=mac_body)
        threading.Thread(target=lambda: (os.write(w, data), os.close(w))).start()
        return reader.read_frame(r)
    finally:
        os.close(r)


BAD = [
    ("pickle", lambda k, good: struct.pack("<Q", 9) + b"\x80\x05\x95garbage", "bad magic"),
    ("flipped-header-byte", lambda k, good: good[:33] + bytes([good[33] ^ 1]) + good[34:], "MAC does not match"),
    ("flipped-body-byte", lambda k, good: good[:-40] + bytes([good[-40] ^ 1]) + good[-39:], "MAC does not match"),
    ("flipped-mac-byte", lambda k, good: good[:-1] + bytes([good[-1] ^ 1]), "MAC does not match"),
    ("wrong-number", lambda k, good: _frame(k, b'{"$t":[]}      ', seq=5), "frame number 5, expected 0"),
    ("absurd-length", lambda k, good: struct.pack("<4sIQQII", TO_PARENT, 8, 1 << 40, 0, 0, 0), "the limit is"),
    ("not-json", lambda k, good: _frame(k, b"\x80\x05not json"), "not JSON"),
    ("unknown-tag", lambda k, good: _frame(k, b'{"$x":1}'), "unknown value"),
    ("object-dtype", lambda k, good: _frame(k, b'{"$a":["|O8",[1],0]}', b"\0" * 8), "bad array dtype"),
    ("array-past-body", lambda k, good: _frame(k, b'{"$a":["<f8",[4],0]}', b"\0" * 8), "does not fit the body"),
    ("bytes-left-over", lambda k, good: _frame(k, b'{"$a":["<f8",[1],0]}', b"\0" * 16), "body has 16"),
    ("truncated", lambda k, good: good[:-10], "closed the channel"),
]


@pytest.mark.parametrize("name, make, text", BAD, ids=[b[0] for b in BAD])
def test_a_bad_frame_is_refused_before_anything_is_decoded(name: str, make: Any, text: str) -> None:
    key = os.urandom(32)
    header, pieces = encode(("done", np.arange(4.0)))
    good = _frame(key, header, b"".join(pieces))
    assert _same(_read(good, key), ("done", np.arange(4.0))), "the untouched frame must decode"
    with pytest.raises((BadFrame, EOFError)) as info:
        _read(make(key, good), key)
    assert text in str(info.value), f"{name}: the refusal should say {text!r}, got {str(info.value)!r}"


def test_without_the_body_mac_a_changed_body_fails_its_crc() -> None:
    with _pipe_pair(mac_body=False) as (sender, _, r, _):
        sender.send(("done", np.arange(4.0)))
        data = bytearray(os.read(r, 1 << 16))
    assert _same(_read(bytes(data), sender._key, mac_body=False), ("done", np.arange(4.0))), "the frame as sent"
    data[-40] ^= 1  # a byte of the body
    with pytest.raises(BadFrame) as info:
        _read(bytes(data), sender._key, mac_body=False)
    assert "CRC-32" in str(info.value), f"a changed body must fail its CRC, got {str(info.value)!r}"


# -- targets that write on the channel --------------------------------------------------------


@pytest.mark.parametrize("name, text", CHANNEL_FAULTS, ids=[c[0] for c in CHANNEL_FAULTS])
def test_writing_on_the_channel_fails_that_row_and_the_worker_goes_on(name: str, text: str, marker: Path) -> None:
    target = load_target(str(FAULTY / f"{name}.py"), timeout=0.5)
    try:
        res = target.decompose(ROWS)
        assert res.errors[0] is None and res.errors[2] is None, f"{name}: the rows around it failed: {res.errors}"
        np.testing.assert_array_equal(res.values[[0, 2]], np.zeros((2, 3)), err_msg=f"{name}: the other rows")
        detail = res.errors[1] or ""
        assert "wrote on eulerlab's channel" in detail and text in detail, (
            f"{name}: the NaN row should fail naming the channel and {text!r}, got {detail!r}")
        assert target.decompose(ROWS[:1]).errors == [None], f"{name}: a fresh worker answers the next call"
    finally:
        assert target.worker is not None
        target.worker.close()
    assert not marker.exists(), f"{name}: something unpickled the target's bytes: {marker} exists"


@pytest.mark.parametrize("name, text", CHANNEL_FAULTS, ids=[c[0] for c in CHANNEL_FAULTS])
def test_writing_on_the_channel_ends_in_a_report(name: str, text: str, marker: Path, tmp_path: Path,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    code, printed, data = check_report(FAULTY / f"{name}.py", tmp_path)
    err = capsys.readouterr().err
    assert "Traceback" not in err + printed, f"{name}: eulerlab printed a traceback:\n{(err + printed)[-3000:]}"
    assert data is not None, f"{name}: no JSON report; the output was:\n{printed[-2000:]}"
    assert code == 1, f"{name}: exit status {code}, expected 1 (a property failed)"
    [row] = [p for p in data["properties"] if p["name"] == "non-finite"]
    assert row["status"] == "fail" and "wrote on eulerlab's channel" in row["detail"], (
        f"{name}: non-finite should fail naming the channel, got {row['status']}: {row['detail']!r}")
    cx = row["counterexample"]
    assert cx is not None and "nan" in cx.get("input_nonfinite", {}), f"{name}: not the NaN input: {cx}"
    assert not marker.exists(), f"{name}: something unpickled the target's bytes: {marker} exists"


# -- stderr ---------------------------------------------------------------------------------------


def _rss_mib() -> float:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    raise AssertionError("no VmRSS in /proc/self/status")


def test_a_target_flooding_stderr_costs_neither_disk_nor_memory(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                                  ) -> None:
    temp = tmp_path / "temp"
    temp.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(temp))  # this process's temporary files
    monkeypatch.setenv("TMPDIR", str(temp))  # the worker's (a process of its own: the attribute is not its)
    target = load_target(str(FAULTY / "flood_stderr.py"), timeout=60)
    assert target.worker is not None
    worker = target.worker
    try:
        before = _rss_mib()
        t0 = time.perf_counter()
        first = target.decompose(ROWS[:1])
        seconds = time.perf_counter() - t0
        grew = _rss_mib() - before
        deadline = time.monotonic() + 10  # the last MiB may still be in the pipe when the call returns
        while (flooded := worker._stderr.total if worker._stderr is not None else 0) < 200 << 20:
            if time.monotonic() > deadline:
                break
            time.sleep(0.01)
        assert first.errors == [None], f"the flooding call should still answer: {first.errors}"
        assert flooded >= 200 << 20, f"the worker wrote 200 MiB on stderr, the parent read {flooded} bytes"
        assert grew < 32, f"the parent's memory grew by {grew:.0f} MiB while 200 MiB of stderr went by"
        assert seconds < 60, f"the flood took {seconds:.0f} s: the worker was held up writing stderr"
        on_disk = sum(f.stat().st_size for f in temp.rglob("*") if f.is_file())
        assert on_disk == 0, f"{on_disk} bytes of temporary files for the worker's stderr, expected none"
        progress = os.fstat(worker._held.progress_fd).st_size
        assert progress <= 64, f"the progress record is {progress} bytes, expected a few"
        res = target.decompose(ROWS)
        assert "exited with status 3" in (res.errors[1] or "") and "these are my last words" in (res.errors[1] or ""), (
            f"the crash should quote the last words after the flood, got {res.errors[1]!r}")
    finally:
        worker.close()


# -- processes the target leaves behind ---------------------------------------------------------


@pytest.fixture
def pid_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    path = tmp_path / "pids"
    path.touch()
    monkeypatch.setenv("EULERLAB_TEST_PIDS", str(path))
    return path


def _wait_for(pids: Path, count: int, seconds: float = 10.0) -> list[int]:
    deadline = time.monotonic() + seconds
    while len(_pids(pids)) < count and time.monotonic() < deadline:
        time.sleep(0.02)
    return _pids(pids)


def test_no_process_of_the_target_outlives_its_worker(pid_file: Path) -> None:
    target = load_target(str(FAULTY / "forker.py"), timeout=2)
    assert target.worker is not None
    try:
        assert target.decompose(ROWS[:1]).errors == [None], "forker answers a plain row"
        first = _wait_for(pid_file, 50)
        assert len(first) == 50, f"the target should have started 50 processes, {len(first)} wrote their pid"
        assert all(map(alive, first)), "the target's processes run while its worker does"
        res = target.decompose(ROWS)  # the NaN row segfaults the worker, holding the channel open
        assert "SIGSEGV" in (res.errors[1] or ""), f"the NaN row: {res.errors[1]!r}"
        still = [p for p in first if alive(p)]
        assert not still, f"{len(still)} of the crashed worker's 50 processes still run: {still[:10]}"
    finally:
        target.worker.close()
    every = _pids(pid_file)
    still = [p for p in every if alive(p)]
    assert len(every) > 50 and not still, (
        f"after close, {len(still)} of the {len(every)} processes the target started still run: {still[:10]}")


def test_a_check_of_a_forking_target_leaves_no_process(pid_file: Path, tmp_path: Path) -> None:
    report = tmp_path / "report.json"
    done = subprocess.run([sys.executable, "-m", "eulerlab.cli", "check", str(FAULTY / "forker.py"), "--budget", "1",
                           "--timeout", "0.5", "--json", str(report)], cwd=ROOT, capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 1, f"exit status {done.returncode}, expected 1; stderr: {done.stderr[-2000:]}"
    assert "Traceback" not in done.stderr, f"eulerlab printed a traceback: {done.stderr[-2000:]}"
    every = _pids(pid_file)
    still = [p for p in every if alive(p)]
    assert every and not still, f"{len(still)} of the {len(every)} processes the target started outlived the check"


# -- SIGTERM -----------------------------------------------------------------------------------------


def _progress_file(worker: int) -> str | None:
    """The path of the worker's progress record as its memory map names it (a memfd's is no path)."""
    try:
        maps = Path(f"/proc/{worker}/maps").read_text()
    except OSError:
        return None
    for line in maps.splitlines():
        if "eulerlab-progress" in line:
            return line.split(None, 5)[-1].replace(" (deleted)", "")
    return None


def test_sigterm_kills_the_workers_and_removes_their_files(pid_file: Path, tmp_path: Path) -> None:
    temp = tmp_path / "temp"
    temp.mkdir()
    env = {**os.environ, "TMPDIR": str(temp)}
    proc = subprocess.Popen([sys.executable, "-m", "eulerlab.cli", "check", str(FAULTY / "sleepy_forker.py"),
                             "--timeout", "60", "--json", str(tmp_path / "report.json")],
                            cwd=ROOT, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        children = _wait_for(pid_file, 6, seconds=120)
        workers = children_of(proc.pid, b"eulerlab.targets._worker_main")
        progress = [p for p in map(_progress_file, workers) if p]
        assert len(children) == 6 and workers and progress, (
            f"the check should be running: children {children}, workers {workers}, progress files {progress}")
        time.sleep(0.3)
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 143, f"exit status {proc.returncode}, expected 143; stderr: {err[-2000:]}"
    assert err.strip().splitlines()[-1:] == ["eulerlab: terminated by SIGTERM"] and "Traceback" not in err, (
        f"SIGTERM should end in one line on stderr, got {err[-2000:]!r}")
    left = [p for p in progress if os.path.exists(p)] + [str(p) for p in temp.glob("eulerlab-progress-*")]
    assert not left, f"progress files left behind: {left}"
    survivors = [p for p in workers if alive(p)] + [p for p in children if alive(p)]
    assert not survivors, f"processes of the run still alive after SIGTERM: {survivors}"


def test_a_worker_whose_parent_is_already_gone_exits_at_once() -> None:
    """The worker arms its own death signal (it is started without a preexec_fn): started for a
    parent that is not its parent (that ended before the signal was armed), it exits at once, status 1,
    before it imports anything of the target."""
    from eulerlab.targets._parent import PARENT_ENV
    from eulerlab.targets._worker import WORKER_PROGRAM

    proc = subprocess.run([sys.executable, "-c", WORKER_PROGRAM], env={**os.environ, PARENT_ENV: "1"},
                          input=b"", capture_output=True, timeout=60)
    assert proc.returncode == 1 and not proc.stderr, (
        f"expected exit status 1 and nothing on stderr, got {proc.returncode}: {proc.stderr[-1000:]!r}")


#: each kind of child, as the target that starts it and the marker of its command line: a Python
#: target's worker (which arms itself) and an ``exec:`` program (armed by the Python program that then
#: executes it in its place)
STARTED = {
    "python-target-worker": ("examples/my_euler.py", b"eulerlab.targets._worker_main"),
    "exec-program": (f"exec:{sys.executable} tests/faulty/_protocol_program.py answers", b"_protocol_program.py"),
}


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="PR_SET_PDEATHSIG is Linux's")
@pytest.mark.parametrize("spec, marker", STARTED.values(), ids=STARTED.keys())
def test_a_child_started_from_a_process_with_threads_is_not_forked(spec: str, marker: bytes) -> None:
    """jax runs threads; a fork of such a process (a Popen with a preexec_fn) can deadlock and jax warns
    of it. Every child is started without one (vfork) and is armed to die with eulerlab before its
    program runs: no warning, and it does not keep the SIGINT and SIGTERM its starting thread held
    (test_finite_runs.py checks that it dies with an eulerlab killed by SIGKILL)."""
    code = f"""if True:
        import warnings, jax.numpy as jnp, numpy as np
        jnp.zeros(3).block_until_ready()  # jax's threads are running
        warnings.simplefilter("always")
        from eulerlab.properties import load_target
        from tests._runs import children_of
        import os
        with load_target({spec!r}, "ZYX") as t:
            assert np.isfinite(t.decompose(np.eye(3)[None]).values).all()
            (child,) = children_of(os.getpid(), {marker!r})
            status = open(f"/proc/{{child}}/status").read()
            print([line for line in status.splitlines() if line.startswith("SigBlk")][0])
        print("ok")
    """
    proc = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0 and proc.stdout.strip().endswith("ok") and "fork" not in proc.stderr, (
        f"expected a quiet start, got status {proc.returncode}\nstdout: {proc.stdout}\nstderr: {proc.stderr[-3000:]}")
    blocked = int(proc.stdout.split()[1], 16)
    held = (1 << (signal.SIGINT - 1)) | (1 << (signal.SIGTERM - 1))
    assert not blocked & held, f"the child should not hold SIGINT or SIGTERM blocked, SigBlk = {blocked:#x}"


#: what a program sees of how it was started, and what that must show ({fd}: the descriptor passed):
#: its signal masks (read by the program itself), its eulerlab variable and its descriptors
_SHOWN = {"signals": (["grep", "-E", "^Sig(Blk|Ign)", "/proc/self/status"], ["SigBlk:", "SigIgn:"]),
          "environment and descriptors": (["sh", "-c", 'echo "parent=$EULERLAB_PARENT_PID"; ls /proc/$$/fd'],
                                          ["parent=\n", "\n{fd}\n"])}


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="/proc is Linux's")
@pytest.mark.parametrize("argv, shows", _SHOWN.values(), ids=_SHOWN.keys())
def test_a_program_starts_as_a_plain_subprocess_would(argv: list[str], shows: list[str]) -> None:
    """A program eulerlab did not write, started armed (through the Python program that executes it
    in its place), begins as ``subprocess.Popen`` would begin it: the same blocked and ignored signals
    (Python's own ignored SIGPIPE and SIGXFSZ given back their defaults), no eulerlab variable, and
    only its standard descriptors plus those passed."""
    from eulerlab.targets._supervisor import Child

    keep_r, keep_w = os.pipe()
    try:
        child = Child(argv, pass_fds=(keep_w,))
        assert child.proc.stdout is not None
        armed = child.proc.stdout.read().decode()
        child.kill()
        plain = subprocess.run(argv, pass_fds=(keep_w,), capture_output=True, text=True, timeout=30).stdout
    finally:
        os.close(keep_r)
        os.close(keep_w)
    assert armed == plain, f"started armed:\n{armed}\nstarted plainly:\n{plain}"
    missing = [text for text in (t.format(fd=keep_w) for t in shows) if text not in armed]
    assert not missing, f"expected {missing} in what the program printed: {armed!r}"


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="PR_SET_PDEATHSIG is Linux's")
def test_without_a_python_to_launch_it_a_program_is_armed_by_a_preexec_fn(tmp_path: Path) -> None:
    """An interpreter that does not know its own executable (``sys.executable`` empty, as embedded
    ones may) cannot run the launcher: the program is started the old way, armed by a ``preexec_fn``,
    and still dies with the process that started it."""
    pid_file = tmp_path / "pid"
    code = f"""if True:
        import os, signal, sys, time
        sys.executable = ""
        from eulerlab.targets._supervisor import Child
        child = Child(["sh", "-c", "echo $$ > {pid_file}.tmp && mv {pid_file}.tmp {pid_file}; exec sleep 60"])
        while not os.path.exists("{pid_file}"):
            time.sleep(0.01)
        print("started", child.pid, flush=True)
        os.kill(os.getpid(), signal.SIGKILL)  # no cleanup of ours runs: only the armed signal can end it
    """
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert proc.returncode == -signal.SIGKILL and proc.stdout.startswith("started"), (
        f"expected the process killed after starting the program, got {proc.returncode}: {proc.stdout} {proc.stderr}")
    pid = int(pid_file.read_text())
    deadline = time.monotonic() + 10
    while alive(pid) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not alive(pid), f"the program (pid {pid}) outlived the process that started it"


#: programs that cannot start: (the file's text and mode, or None for no file; the error Popen raises)
CANNOT_START = {
    "missing": (None, FileNotFoundError),
    "not-executable": (("#!/bin/sh\n", 0o644), PermissionError),
    "neither-script-nor-binary": (("plain text\n", 0o755), OSError),
}


@pytest.mark.parametrize("file, error", CANNOT_START.values(), ids=CANNOT_START.keys())
def test_a_program_that_cannot_start_raises_what_popen_raises(file: tuple[str, int] | None, error: type[OSError],
                                                               tmp_path: Path) -> None:
    """Started armed, a program that cannot be executed raises in eulerlab, as ``subprocess.Popen``
    does: the same exception, errno and file name (``exec:`` reports them as "cannot start ...")."""
    from eulerlab.targets._supervisor import Child

    program = tmp_path / "program"
    if file is not None:
        program.write_text(file[0])
        program.chmod(file[1])
    with pytest.raises(error) as plain:
        subprocess.Popen([str(program), "--x"])
    with pytest.raises(OSError) as armed:
        Child([str(program), "--x"])
    got, want = armed.value, plain.value
    assert (type(got), got.errno, got.filename) == (type(want), want.errno, want.filename), (
        f"expected {want!r} naming {want.filename!r}, got {got!r} naming {got.filename!r}")
