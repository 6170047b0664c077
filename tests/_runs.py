"""What the fault-injection tests share: a check run through the CLI, in this process, that
returns what a user sees (exit status, printed text) and the JSON report it wrote; a C library
compiled for the ``lib:`` tests; and the processes a test starts, watches and stops with a signal."""

from __future__ import annotations

import fcntl
import json
import os
import shutil
import signal
import subprocess
import time
from collections.abc import Callable
from io import StringIO
from pathlib import Path
from typing import Any

import pytest
from rich.console import Console

from eulerlab.cli import main


def made_once(stored: Path, make: Callable[[], bytes]) -> bytes:
    """The bytes of ``stored``, made by ``make`` in the first process of a test session that asks
    (xdist workers share the folder): a lock file beside it makes the others wait, then read them."""
    with open(stored.with_name(stored.name + ".lock"), "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)  # released when the file closes
        if not stored.exists():
            tmp = stored.with_name(stored.name + ".tmp")
            tmp.write_bytes(make())
            tmp.replace(stored)
        return stored.read_bytes()


#: the tests that spend their time waiting, not computing (on a hang, a stalled program, a deadline:
#: 2-17 s each, under 0.35 CPU-s a second): one xdist worker runs them one after another, so that no
#: two of them sleep at once while the suite is CPU-bound (`make test` runs 3 workers on 2 cores: one
#: asleep costs nothing, two leave a core idle). xdist schedules groups first, the largest first.
WAITS = pytest.mark.xdist_group("waits")

#: CI sets EULERLAB_REQUIRE_TOOLCHAINS: there a missing toolchain (or an unreachable npm registry) fails a test
REQUIRE_TOOLCHAINS = bool(os.environ.get("EULERLAB_REQUIRE_TOOLCHAINS"))


def shared_folder(factory: pytest.TempPathFactory, name: str) -> Path:
    """The folder ``name`` below the session's temporary folder that every xdist worker of the session
    shares (each worker's own basetemp is one level below it); made on first use."""
    base = factory.getbasetemp()
    if os.environ.get("PYTEST_XDIST_WORKER"):
        base = base.parent
    folder = base / name
    folder.mkdir(parents=True, exist_ok=True)
    return folder


def toolchain(what: str, missing: list[str]) -> dict[str, str]:
    """A build's outcome where the tools ``missing`` are not on PATH: ``{}`` when none is, else a skip
    (a failure under EULERLAB_REQUIRE_TOOLCHAINS) naming them (see :func:`settle`)."""
    if not missing:
        return {}
    reason = f"{what}: the toolchain is missing: {', '.join(missing)} not on PATH"
    return {"fail": f"{reason} (EULERLAB_REQUIRE_TOOLCHAINS is set)"} if REQUIRE_TOOLCHAINS else {"skip": reason}


def run_build(steps: tuple[tuple[str, ...], ...], cwd: Path, what: str) -> dict[str, str]:
    """Run the build ``steps`` (argv each) in ``cwd``: ``{}`` when each exits 0, else ``{"fail": ...}``
    with the step, its exit status and the end of its output, or ``{"skip": ...}`` where the step is
    ``npm install`` and EULERLAB_REQUIRE_TOOLCHAINS is not set (the registry may be out of reach)."""
    for step in steps:
        proc = subprocess.run(step, cwd=cwd, capture_output=True, text=True, timeout=600)
        output = (proc.stdout + proc.stderr)[-3000:]
        if proc.returncode == 0:
            continue
        if step[:2] == ("npm", "install") and not REQUIRE_TOOLCHAINS:
            return {"skip": f"{what}: `npm install` failed (is the npm registry reachable?):\n{output}"}
        return {"fail": f"building {what}: `{' '.join(step)}` exited {proc.returncode}, expected 0:\n{output}"}
    return {}


def settle(outcome: dict[str, str]) -> None:
    """Skip or fail the test as a build's outcome (:func:`toolchain`, :func:`run_build`) says; nothing
    where it built."""
    if "skip" in outcome:
        pytest.skip(outcome["skip"])
    if "fail" in outcome:
        pytest.fail(outcome["fail"])


def check_report(target: str | Path, tmp_path: Path, *extra: str, budget: str = "1",
                 timeout: str | None = "0.5") -> tuple[int, str, dict[str, Any] | None]:
    """``eulerlab check TARGET --budget 1 --timeout 0.5 --json tmp_path/report.json EXTRA...``:
    (exit status, printed text, the report or None when none was written)."""
    out = StringIO()
    report = tmp_path / "report.json"
    limits = ["--budget", budget] + (["--timeout", timeout] if timeout is not None else [])
    code = main(["check", str(target), *limits, "--json", str(report), *extra], console=Console(file=out, width=250))
    data = json.loads(report.read_text()) if report.exists() else None
    return code, out.getvalue(), data


def build_library(folder: Path, name: str, source: str) -> Path:
    """``source`` (C) compiled with the system's C compiler into ``folder/lib<name>.so``; skips the
    test where there is none (CI installs gcc)."""
    compiler = shutil.which("cc") or shutil.which("gcc")
    if compiler is None:
        pytest.skip("no C compiler (cc or gcc) on PATH")
    (folder / f"{name}.c").write_text(source)
    subprocess.run([compiler, "-O2", "-shared", "-fPIC", "-o", f"lib{name}.so", f"{name}.c", "-lm"], cwd=folder,
                   check=True)
    return folder / f"lib{name}.so"


def children_of(parent: int, marker: bytes) -> list[int]:
    """The pids of ``parent``'s children whose command line holds ``marker`` (Linux /proc)."""
    found = []
    for name in os.listdir("/proc"):
        if not name.isdigit():
            continue
        try:
            ppid = int(Path(f"/proc/{name}/stat").read_text().rsplit(")", 1)[1].split()[1])
            cmdline = Path(f"/proc/{name}/cmdline").read_bytes()
        except (OSError, IndexError, ValueError):
            continue
        if ppid == parent and marker in cmdline:
            found.append(int(name))
    return found


def alive(pid: int) -> bool:
    """True while process ``pid`` runs (a zombie, dead but not yet reaped, is not alive; Linux /proc)."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] not in ("Z", "X")
    except (OSError, IndexError):
        return False


def wait_for(condition: Callable[[], object], seconds: float) -> None:
    """Poll ``condition`` every 50 ms until it is true or ``seconds`` have passed."""
    deadline = time.monotonic() + seconds
    while not condition() and time.monotonic() < deadline:
        time.sleep(0.05)


def stop_with(proc: subprocess.Popen[bytes], sig: int, *, ready: Callable[[], object], settle: float,
              timeout: float) -> tuple[bytes, float]:
    """Send ``sig`` to ``proc`` once ``ready()`` (polled for at most 60 s) and ``settle`` seconds more
    have passed: (its stderr, the seconds from the signal to its exit). A process still running
    ``timeout`` s after the signal fails the test with its stderr (and every thread's stack, where it
    was started with ``-X faulthandler``); it is killed if it still runs when this returns or raises."""
    try:
        wait_for(ready, 60)
        time.sleep(settle)
        assert proc.poll() is None, f"the process ended before the signal: exit {proc.returncode}, " \
                                    f"stderr {proc.communicate()[1].decode()[-1500:]!r}"
        t0 = time.monotonic()
        proc.send_signal(sig)
        try:
            _, err = proc.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            # a process started with -X faulthandler prints every thread's stack on SIGABRT: where it hung
            proc.send_signal(signal.SIGABRT)
            try:
                _, err = proc.communicate(timeout=10)
            except subprocess.TimeoutExpired:
                err = b"(no stack: it did not end on SIGABRT either)"
            raise AssertionError(f"still running {timeout} s after {signal.Signals(sig).name}; its stderr and "
                                 f"stacks:\n{(err or b'').decode(errors='replace')[-6000:]}") from None
        return err or b"", time.monotonic() - t0
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
