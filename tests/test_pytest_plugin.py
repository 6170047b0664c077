"""The pytest plugin: ``pytest properties --impl TARGET`` runs the catalogue as ordinary tests."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _pytest(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "pytest", "properties", "-q", "-p", "no:cacheprovider",
                           "--impl-budget", "2", "--impl-sweep", "3000", *args],
                          cwd=ROOT, capture_output=True, text=True, timeout=600)


def test_a_correct_implementation_passes_the_suites() -> None:
    proc = _pytest("--impl", "tests/corpus/correct_zxz_batched.py")
    assert proc.returncode == 0, proc.stdout[-3000:]
    assert " passed" in proc.stdout and "failed" not in proc.stdout


def test_a_buggy_implementation_fails_with_readable_ids() -> None:
    proc = _pytest("--impl", "tests/corpus/bug_no_lock_branch.py")
    assert proc.returncode == 1, proc.stdout[-3000:]
    assert "test_round_trip[ZYX-exact-lock]" in proc.stdout, proc.stdout[-3000:]
    assert "reproduce: import numpy as np" in proc.stdout


def test_seq_option_and_adapter_name() -> None:
    proc = _pytest("--impl", "eulerlab", "--seq", "zxz", "-k", "round_trip")
    assert proc.returncode == 0, proc.stdout[-3000:]
    assert "[zxz-" in subprocess.run([sys.executable, "-m", "pytest", "properties", "--collect-only", "-q",
                                      "--impl", "eulerlab", "--seq", "zxz", "-p", "no:cacheprovider"],
                                     cwd=ROOT, capture_output=True, text=True).stdout


def test_without_impl_everything_skips() -> None:
    proc = _pytest()
    assert proc.returncode == 0 and "skipped" in proc.stdout, proc.stdout[-2000:]
