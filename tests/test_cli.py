"""The command line: demo, conventions, usage errors."""

from __future__ import annotations

import subprocess
import sys

import pytest

from eulerlab.cli import main


def test_demo_runs(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["demo"]) == 0
    out = capsys.readouterr().out
    assert "euler(alpha, theta, beta)" in out and "XZ" in out and "atan2(-r12, -r13)" in out


def test_conventions_lists_all(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["conventions"]) == 0
    out = capsys.readouterr().out
    for seq in ("XYZ", "zxz", "aerospace"):
        assert seq in out


def test_bad_sequence_is_a_usage_error(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["conventions", "XXY"]) == 2
    out = capsys.readouterr().out
    assert "XXY" in out and "Traceback" not in out


def test_console_script() -> None:
    proc = subprocess.run([sys.executable, "-m", "eulerlab.cli", "--help"], capture_output=True, text=True)
    assert proc.returncode == 0 and "demo" in proc.stdout
