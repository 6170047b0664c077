"""Fault injection: Python targets that hang, exit, crash, raise KeyboardInterrupt, return
garbage, are slow or print, checked through the CLI. Each run must end in a report whose failing
property names the cause and the input that caused it; the exit status is eulerlab's (1 a
property failed, 0 all passed, 2 usage), never the target's."""

from __future__ import annotations

import functools
import json
import os
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from eulerlab import compose
from eulerlab.properties import load_target
from tests._runs import WAITS, check_report, made_once

FAULTY = Path(__file__).parent / "faulty"

#: the checks that tests/test_faults_reports.py reads too: segfault_at_lock's worker dies on the exact-lock
#: rows of many properties (some 10 CPU-s of worker start-ups), one run for both files' assertions
SHARED_CHECKS = ("segfault_at_lock",)


def _check(name: str) -> tuple[int, str, dict[str, Any] | None, float]:
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        code, printed, data = check_report(FAULTY / f"{name}.py", Path(tmp))
        return code, printed, data, time.perf_counter() - t0


@functools.cache
def fault_check(name: str) -> tuple[int, str, dict[str, Any] | None, float]:
    """``check_report(tests/faulty/NAME.py)`` (``--budget 1 --timeout 0.5``): (exit status, printed
    text, the JSON report or None, the seconds it took). A name in :data:`SHARED_CHECKS` is checked
    once per test session: by the first xdist worker that asks, in the folder the workers share
    (tests/conftest.py), under a lock (:func:`tests._runs.made_once`)."""
    root = os.environ.get("EULERLAB_TEST_SHARED")
    if name not in SHARED_CHECKS or os.environ.get("PYTEST_XDIST_WORKER") is None or root is None:
        return _check(name)
    folder = Path(root) / "fault-checks"
    folder.mkdir(parents=True, exist_ok=True)
    code, printed, data, seconds = json.loads(made_once(folder / f"{name}.json",
                                                        lambda: json.dumps(_check(name)).encode()))
    return code, printed, data, seconds


# (file, exit status, a property that must fail, text its detail must hold, the trigger is NaN)
FAULTS = [
    ("hang_always", 1, "responsive[decompose]", "hung on each of its", False),
    ("hang_on_nan", 1, "non-finite", "did not return within", True),
    ("hang_unstoppable", 1, "non-finite", "the worker was killed", True),
    ("exit_zero", 1, "non-finite", "SystemExit: 0", True),
    ("exit_always", 1, "round-trip[haar]", "SystemExit: 0", False),
    ("os_exit", 1, "non-finite", "exited with status 0", True),
    ("segfault", 1, "non-finite", "killed by SIGSEGV", True),
    ("segfault_at_lock", 1, "round-trip[exact-lock]", "killed by SIGSEGV", False),
    ("keyboard_interrupt", 1, "non-finite", "KeyboardInterrupt", True),
    ("garbage_string", 1, "round-trip[haar]", "'yaw pitch roll'", False),
    ("garbage_none", 1, "round-trip[haar]", "returned None", False),
    ("garbage_object", 1, "orthonormal[random]", "returned <object object", False),
    ("garbage_shape", 1, "round-trip[haar]", "returned shape (4,), expected (3,)", False),
    ("slow", 0, None, None, False),
    ("noisy", 0, None, None, False),
]


#: the targets whose check mostly waits (on hangs, on a slow target): tests/_runs.py's WAITS
WAITING = ("hang_always", "hang_unstoppable", "slow")


@pytest.mark.parametrize("name, status, prop, text, nan_trigger",
                         [pytest.param(*f, id=f[0], marks=[WAITS] if f[0] in WAITING else []) for f in FAULTS])
def test_a_misbehaving_target_ends_in_a_report(name: str, status: int, prop: str | None, text: str | None,
                                               nan_trigger: bool) -> None:
    code, printed, data, seconds = fault_check(name)
    assert data is not None, f"{name}: no JSON report was written; the output was:\n{printed[-2000:]}"
    assert code == status, f"{name}: exit status {code}, expected {status}; failed: " + ", ".join(
        p["name"] for p in data["properties"] if p["status"] == "fail")
    assert "wrote" in printed, f"{name}: the run did not finish its report:\n{printed[-2000:]}"
    assert seconds < 120, f"{name}: the check took {seconds:.0f} s; misbehaviour must not stall the run"
    if prop is None:
        return
    [row] = [p for p in data["properties"] if p["name"] == prop]
    assert row["status"] == "fail", f"{name}: {prop} is {row['status']}, expected a failure naming {text!r}"
    assert text in row["detail"], f"{name}: {prop}'s detail should name the cause {text!r}, got {row['detail']!r}"
    if prop.startswith("responsive["):  # every call hung, whatever its input: the finding has no one input
        assert row["rows_failed"] == row["rows_run"] >= 2, f"{name}: expected the hung calls counted, got {row}"
        return
    cx = row["counterexample"]
    assert cx is not None and cx["input"] is not None, f"{name}: {prop} has no counterexample: {row}"
    if nan_trigger:  # the input that caused it: strict JSON writes its NaN as null and says so
        assert "nan" in cx.get("input_nonfinite", {}), f"{name}: the counterexample is not the NaN input: {cx}"
    assert row["repro"] and "load_target(" in row["repro"], f"{name}: no reproduction: {row['repro']!r}"


def test_a_target_that_exits_on_import_is_a_usage_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, printed, data = check_report(FAULTY / "exit_on_import.py", tmp_path)
    err = capsys.readouterr().err
    assert code == 2, f"exit status {code}, expected 2 (usage error); stderr: {err!r}"
    assert "SystemExit" in err and "exit_on_import.py" in err, f"the error should say what happened: {err!r}"
    assert data is None, "no report for a target that could not be loaded"


def test_the_worker_comes_back_after_a_crash_and_keeps_the_other_rows() -> None:
    target = load_target(str(FAULTY / "segfault_at_lock.py"), timeout=0.5)
    m = np.stack([np.eye(3), [[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]], np.eye(3)])
    res = target.decompose(m)
    assert res.errors[0] is None and res.errors[2] is None, f"rows around the crash failed: {res.errors}"
    assert res.errors[1] is not None and "SIGSEGV" in res.errors[1], f"the crashing row: {res.errors[1]!r}"
    np.testing.assert_array_equal(res.values[[0, 2]], np.zeros((2, 3)), err_msg="the other rows' answers")
    assert target.decompose(m[:1]).errors == [None], "a fresh worker answers the next call"


def test_mutation_inside_the_worker_is_seen_by_the_caller() -> None:
    target = load_target(str(Path(__file__).parent / "corpus" / "bug_mutates_input.py"))
    x = np.eye(3)[None].copy() if target.batched else np.eye(3).copy()
    x *= 1 + 1e-9
    keep = x.copy()
    target.call_raw("decompose", x)
    assert not np.array_equal(x, keep), "the target modified its copy in the worker; the caller's array must show it"


def test_isolated_and_in_process_targets_agree() -> None:
    spec = str(Path(__file__).parent / "corpus" / "correct_zxz_batched.py")
    local, isolated = load_target(spec, isolate=False), load_target(spec)
    m = np.random.default_rng(0).standard_normal((50, 3, 3))
    a, b = local.decompose(m), isolated.decompose(m)
    np.testing.assert_array_equal(a.values, b.values, err_msg="isolation changed the answers")
    assert a.errors == b.errors, f"in-process errors {a.errors[:3]}..., isolated {b.errors[:3]}..."


def _members() -> list[tuple[str, object]]:
    import importlib

    from eulerlab import adapters
    from eulerlab.adapters._native import NATIVE

    found: list[tuple[str, object]] = []
    for folder in ("corpus", "faulty"):
        for path in sorted((Path(__file__).parent / folder).glob("[!_]*.py")):
            if path.stem == "exit_on_import":
                continue
            found.append((f"{folder}/{path.stem}", importlib.import_module(f"tests.{folder}.{path.stem}")))
    for name, module in adapters.REGISTRY.items():
        found.append((f"adapter/{name}", importlib.import_module(module).ADAPTER))
    found += [(f"adapter/{name}", a) for name, a in NATIVE.items()]
    return found


@pytest.mark.parametrize("name, obj", _members(), ids=[n for n, _ in _members()])
def test_every_adapter_and_corpus_member_satisfies_the_contract(name: str, obj: object) -> None:
    from eulerlab.targets._contract import satisfies

    assert satisfies(obj), f"{name} has no compose/decompose with a string `convention`: {obj!r}"


# A target that reports, when called, which of eulerlab's modules its worker had loaded before the
# target itself was imported, and then uses the package as any user's code would.
_CORE_PROBE = '''
import sys
LOADED_FIRST = sorted(m for m in ("eulerlab.ambiguity", "eulerlab.oracle", "eulerlab.so3") if m in sys.modules)
import eulerlab
from eulerlab import decompose as _decompose
from eulerlab.targets import load_target  # the targets package's own names too
convention = "ZYX"
def decompose(m):
    if LOADED_FIRST:
        raise RuntimeError(f"loaded before the target: {LOADED_FIRST}")
    return _decompose(m, "ZYX", degrees=False) if callable(load_target) and eulerlab.so3 else None
'''


def test_a_worker_starts_without_the_core_and_its_target_gets_the_whole_package(tmp_path: Path) -> None:
    """The worker imports only its own modules at start (the core's ``__init__`` costs 0.15 s a
    start); a target that imports eulerlab gets the full package, the same module objects."""
    path = tmp_path / "core_probe.py"
    path.write_text(_CORE_PROBE)
    target = load_target(str(path))
    angles = np.array([[0.3, -0.2, 0.1]])
    res = target.decompose(compose(angles, "ZYX"))
    assert res.errors == [None], f"the probe target failed: {res.errors}"
    assert np.allclose(res.values, angles, atol=1e-15), f"expected {angles}, got {res.values}"


# A target whose decompose answers with its worker's BLAS thread variables, as (OPENBLAS, OMP) or NaN.
_BLAS_PROBE = '''
import os
import numpy as np
convention = "ZYX"
def decompose(m):
    names = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS")
    return np.array([float(os.environ.get(name, "nan")) for name in names] + [0.0])
'''


@pytest.mark.parametrize(("user", "seen"), [
    pytest.param({}, [1.0, np.nan], id="unset-one-thread"),
    pytest.param({"OPENBLAS_NUM_THREADS": "3"}, [3.0, np.nan], id="openblas-set-kept"),
    pytest.param({"OMP_NUM_THREADS": "2"}, [np.nan, 2.0], id="omp-set-kept"),
])
def test_the_worker_runs_openblas_on_one_thread_unless_the_user_chose(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, user: dict[str, str], seen: list[float]) -> None:
    """OpenBLAS's helper threads cost a third of a worker's start (0.10-0.14 CPU-s) and nothing an
    Euler target does needs them; a thread count the user set reaches the target as they set it."""
    for name in ("OPENBLAS_NUM_THREADS", "GOTO_NUM_THREADS", "OMP_NUM_THREADS"):
        monkeypatch.delenv(name, raising=False)
    for name, value in user.items():
        monkeypatch.setenv(name, value)
    path = tmp_path / "blas_probe.py"
    path.write_text(_BLAS_PROBE)
    res = load_target(str(path)).decompose(np.eye(3)[None])
    assert res.errors == [None], f"the probe target failed: {res.errors}"
    assert np.array_equal(res.values[0, :2], seen, equal_nan=True), \
        f"expected (OPENBLAS_NUM_THREADS, OMP_NUM_THREADS) = {seen} in the worker, got {res.values[0, :2]}"
